# Verification: torque-free precession of an axisymmetric body (docs/verification.md). As
# torque_free.yaml with I1 = I2 (x and y, 10 kg m^2) and I3 = 18 kg m^2 about z: the body-frame
# rates (p, q) turn about z at Omega = (I3 - I1) / I1 * r0 while r stays r0.
# tests/sim/verification_test.cpp checks p, q, r against that closed form.
include: [../actuators.yaml, ../sensors.yaml, ../run.yaml]

airframe:
  mass_kg: 30.0
  length_m: 3.2
  span_m: 1.49
  area_m2: 1.10
  chord_m: 0.95
  cm_m: [-1.90, 0.0, 0.0]
  moment_reference_m: [-1.90, 0.0, 0.0]
  inertia_kg_m2: {Ixx: 10.0, Iyy: 10.0, Izz: 18.0, Ixy: 0.0, Ixz: 0.0, Iyz: 0.0}
aero: {enabled: false}
tunnel:
  width_m: 6.5
  height_m: 5.5
  turbulence: {intensity_pct: 0.0, length_scale_m: 0.5, update_s: 0.01}
cables: {}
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

initial_state:
  from: given
  position_m: [0.0, 0.0, 0.0]
  velocity_mps: [0.0, 0.0, 0.0]
  attitude_deg: [0.0, 0.0, 0.0]
  rates_deg_s: [10.0, 0.0, 30.0]   # p0, q0, r0

cases:
  - {id: "precession", input: hold, wind_mps: 35.0, duration_s: 20.0}
