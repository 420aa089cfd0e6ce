# Verification: a body dropped from rest under gravity (docs/verification.md). No cables, no
# aerodynamics, no SAS, no turbulence, no envelope: the CM falls along +z_T (down) as
# z(t) = g t^2 / 2 exactly, at standard gravity. tests/sim/verification_test.cpp checks it within
# 1 um over 2 s. The component files that need no change are the default configuration's own.
include: [../airframe.yaml, ../actuators.yaml, ../sensors.yaml, ../run.yaml]

aero: {enabled: false}
tunnel:
  width_m: 6.5
  height_m: 5.5
  turbulence: {intensity_pct: 0.0, length_scale_m: 0.5, update_s: 0.01}
cables: {}
environment: {gravity_mps2: 9.80665}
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
  rates_deg_s: [0.0, 0.0, 0.0]

cases:
  - {id: "drop", input: hold, wind_mps: 35.0, duration_s: 2.0}
