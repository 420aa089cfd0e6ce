# Verification: the cable rig alone (docs/verification.md). The default rig's two cables
# (config/rig.yaml: the front clamped through the CM station, the rear through a sliding eyelet
# 0.80 m behind the CM) with their damping taken out, no aerodynamics, no SAS, no turbulence,
# no envelope, and no gravity, so the rig's equilibrium is the tunnel centre, level, where every
# cable is straight and carries its pre-tension. tests/sim/verification_test.cpp derives the
# small-oscillation modes by hand from the cables' stiffnesses (each segment k e e' + T/l (I - e e'),
# a sliding eyelet T0 sum (I - e e')/l), flies each mode from its own shape, and checks the
# total energy (kinetic + gravity + the cables' strain energy) over 60 s with gravity put back.
# The component files that need no change are the default configuration's own.
include: [../airframe.yaml, ../actuators.yaml, ../sensors.yaml, ../run.yaml]

aero: {enabled: false}
tunnel:
  width_m: 6.5
  height_m: 5.5
  turbulence: {intensity_pct: 0.0, length_scale_m: 0.5, update_s: 0.01}
cables:   # config/rig.yaml's, with damping_N_s_m 0
  front:
    kind: fixed
    anchor1_m: [0.0, -3.25, 0.0]
    anchor2_m: [0.0, 3.25, 0.0]
    attach_m: [-1.90, 0.0, 0.0]
    pretension_N: 2150.0
    stiffness_N_m: 2000.0
    damping_N_s_m: 0.0
  rear:
    kind: pulley
    anchor1_m: [-0.80, 0.0, -2.75]
    anchor2_m: [-0.80, 0.0, 2.75]
    attach_m: [-2.70, 0.0, 0.0]
    pretension_N: 300.0
    stiffness_N_m: 2000.0
    damping_N_s_m: 0.0
environment: {gravity_mps2: 0.0}
envelope: {enabled: false}
computer: {period_s: 0.005, output_delay_s: 0.0, command_bits: 10}
sas:
  enabled: false   # never engaged: its gains are never used (zero here)
  pitch: {k_rate_s: 0.0, k_attitude: 0.0}
  roll: {k_rate_s: 0.0, k_attitude: 0.0}
  yaw: {k_rate_s: 0.0, k_attitude: 0.0}
  lift: {k_p_rad_m: 0.0, k_i_rad_m_s: 0.0, cmd_limit_deg: 8.0}
  lateral: {k_p_rad_m: 0.0, k_i_rad_m_s: 0.0, cmd_limit_deg: 10.0}

# Released from a small offset in every translation and in yaw: the six modes at once. The test
# replaces it with each mode's own shape.
initial_state:
  from: given
  position_m: [0.01, 0.01, 0.01]
  velocity_mps: [0.0, 0.0, 0.0]
  attitude_deg: [0.0, 0.0, 0.5]
  rates_deg_s: [0.0, 0.0, 0.0]

cases:
  - {id: "cable-rig", input: hold, wind_mps: 35.0, duration_s: 60.0}
