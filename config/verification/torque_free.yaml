# Verification: torque-free tumbling of an asymmetric rigid body (docs/verification.md).
# No cables, no aerodynamics, no gravity, no SAS, no turbulence, no envelope: the body turns
# under Euler's equations alone, I w' = -w x I w, from the given body rates. The principal
# moments are the default airframe's with its product of inertia Ixz taken out (1.4, 18, 19
# kg m^2: x is the axis of least inertia, z of the largest, so the spin about each stays bounded).
# tests/sim/verification_test.cpp flies it against an RK4 of Euler's equations of its own and
# checks the rotational kinetic energy and |H| (docs/verification.md gives the tolerances).
# The component files that need no change are the default configuration's own.
include: [../actuators.yaml, ../sensors.yaml, ../run.yaml]

airframe:   # config/airframe.yaml's, with Ixz = 0
  mass_kg: 30.0
  length_m: 3.2
  span_m: 1.49
  area_m2: 1.10
  chord_m: 0.95
  cm_m: [-1.90, 0.0, 0.0]
  moment_reference_m: [-1.90, 0.0, 0.0]
  inertia_kg_m2: {Ixx: 1.4, Iyy: 18.0, Izz: 19.0, Ixy: 0.0, Ixz: 0.0, Iyz: 0.0}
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
  rates_deg_s: [20.0, 5.0, 10.0]   # p q r

cases:
  # The wind blows (the case needs one) but moves nothing: aero is off.
  - {id: "torque-free", input: hold, wind_mps: 35.0, duration_s: 20.0}
