# A proposed test design for identification in turbulence (issue 20): orthogonal phase-optimised
# multisines (Morelli, AIAA 2003-5426) in place of the Table 4 pulse trains, for the FOG-IMU.
# `wtsim plan config/multisine.yaml --imu fog_analog --records 2` predicts the Cramer-Rao bounds
# before any run: two records of the lateral case (`wtsim run config/multisine.yaml --seeds 2`,
# which `wtsim identify` pools) reach Cn_r within 5 % at one sigma, where the 3211 of 20-03 gives
# hundreds of percent (the FOG's 0.78 deg/s output step dominating its noise). Whether each flies
# within the rig's envelope (the operator's guard at 60 % of the 0.5 rad attitude limit) is in
# docs/analysis.md "Test design", flown over seeds by tools/readme_tables.py. Why two records and
# not one longer one: the gust within each step is the floor of the bound, for the ideal IMU too,
# and a record long enough alone keeps the SAS off for well over a minute, time for the turbulence
# to walk the model towards the guard.
# Why these numbers: the amplitude is shared by the surfaces of a case, and the aileron's roll sets
# it (phi stays below about 16 deg at 3.8 deg); below 0.4 Hz the roll attitude grows without
# adding to the yaw information; four harmonics per surface keep each one's power high at the
# given peak; 40 s of record, twice, is the information the bound needs at that amplitude.
include: [airframe.yaml, aero.yaml, rig.yaml, actuators.yaml, control.yaml, sensors.yaml, run.yaml]

case_defaults:
  wind_mps: 35.0
  sas_off_s: 0.8
  input_start_s: 0.9
  reengage_after_s: 1.0

cases:
  # Lateral: rudder and aileron at once, harmonics of 1/40 s between 0.4 and 2.5 Hz, interleaved.
  - {id: "ms-lat", input: multisine, surfaces: [rudder, aileron], band_hz: [0.4, 2.5], harmonics: 4,
     amplitude_deg: 3.8, input_duration_s: 40.0, duration_s: 46.0}
  # Longitudinal: the elevator alone, harmonics of 1/20 s between 0.2 and 3 Hz.
  - {id: "ms-lon", input: multisine, surfaces: [elevator], band_hz: [0.2, 3.0], harmonics: 12,
     amplitude_deg: 2.0, input_duration_s: 20.0, duration_s: 26.0}
