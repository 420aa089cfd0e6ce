# Verification: the free response of the cable-mounted model with the aerodynamics on and the SAS
# off (docs/verification.md). The default airframe, aerodynamics, cables (with their damping) and
# servos; no turbulence, and the SAS never engaged, so the surfaces stay at their trim
# deflections. The run starts from the trim at 35 m/s plus a small offset (a roll-rate kick here);
# tests/sim/verification_test.cpp replaces it with each oscillatory mode's own shape from the
# linear model (sim/linearize.cpp) and checks the flown frequency and damping against that mode's
# eigenvalue. The component files that need no change are the default configuration's own.
include: [../airframe.yaml, ../aero.yaml, ../actuators.yaml, ../sensors.yaml, ../run.yaml]

tunnel:
  width_m: 6.5
  height_m: 5.5
  turbulence: {intensity_pct: 0.0, length_scale_m: 0.5, update_s: 0.01}
cables:   # config/rig.yaml's
  front:
    kind: fixed
    anchor1_m: [0.0, -3.25, 0.0]
    anchor2_m: [0.0, 3.25, 0.0]
    attach_m: [-1.90, 0.0, 0.0]
    pretension_N: 2150.0
    stiffness_N_m: 2000.0
    damping_N_s_m: 20.0
  rear:
    kind: pulley
    anchor1_m: [-0.80, 0.0, -2.75]
    anchor2_m: [-0.80, 0.0, 2.75]
    attach_m: [-2.70, 0.0, 0.0]
    pretension_N: 300.0
    stiffness_N_m: 2000.0
    damping_N_s_m: 20.0
environment: {gravity_mps2: 9.80665}
envelope:   # config/rig.yaml's; the offsets are far inside it
  position_limit_m: [0.6, 1.2, 1.2]
  attitude_limit_deg: [35.0, 25.0, 35.0]
  guard_fraction: 0.5
computer: {period_s: 0.005, output_delay_s: 0.0, command_bits: 10}
sas:
  enabled: false   # never engaged: its gains are never used (zero here); the trim is the same
  pitch: {k_rate_s: 0.0, k_attitude: 0.0}
  roll: {k_rate_s: 0.0, k_attitude: 0.0}
  yaw: {k_rate_s: 0.0, k_attitude: 0.0}
  lift: {k_p_rad_m: 0.0, k_i_rad_m_s: 0.0, cmd_limit_deg: 8.0}
  lateral: {k_p_rad_m: 0.0, k_i_rad_m_s: 0.0, cmd_limit_deg: 10.0}

initial_state:
  from: trim
  offset: {rates_deg_s: [1.0, 0.0, 0.0]}

cases:
  - {id: "free-response", input: hold, wind_mps: 35.0, duration_s: 20.0}
