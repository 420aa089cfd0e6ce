# The test cases of memo TM-705 Table 4, and the default configuration `wtsim run` flies.
# Response tests (sec. 3.2): trimmed with control ON, control OFF, the test input on one surface
# added to its trim deflection, control ON again `reengage_after_s` after the input ends (or at
# once when the envelope guard trips). Static tests: fixed wind (21-1..3) with a control
# OFF -> ON transient as in fig. 16, and the alpha-sweep 40.4 -> 30 m/s with control ON.
include: [airframe.yaml, aero.yaml, rig.yaml, actuators.yaml, control.yaml, sensors.yaml, run.yaml]

# Optional, not set here: initial_state (top level, or per case: a case's own replaces it as a
# whole; docs/physics.md "Initial state and switches"). Default `from: trim`: the SAS-engaged trim at the
# case's wind, plus an optional `offset: {position_m, velocity_mps, attitude_deg, rates_deg_s}`
# (each default [0, 0, 0]; position and velocity in the tunnel frame T, attitude phi theta psi,
# body rates p q r). `from: given` with position_m, velocity_mps, attitude_deg (3-2-1),
# rates_deg_s and surfaces_deg (de da dr, default [0, 0, 0]) starts there, no trim solved;
# sas.enabled: false only.
case_defaults:
  # Assumed: Table 4 does not give the response tests' wind speed; 35 m/s is mid-range of the
  # 30-40.4 m/s the memo flew.
  wind_mps: 35.0
  # The settled-window metrics (docs/analysis.md "Metrics") need 10 s from 3 s after re-engagement to the
  # record's end, for their 0.2 Hz band. Doublets and 3211s re-engage by 4.0 s (19-03: 0.9 + 2.1 +
  # 1.0), so 20 s leaves 13 s or more; the M-sequences re-engage at 8.1 s (elevator, 31 x 0.2 s)
  # and 8.72 s (rudder, 31 x 0.22 s) and fly 25 s (their own `duration_s`).
  duration_s: 20.0
  sas_off_s: 0.8          # control OFF shortly before the input
  input_start_s: 0.9      # fig. 18: the input begins 0.9 s after the record starts
  reengage_after_s: 1.0   # assumed: control ON again 1 s after the input ends
  mseq:
    # Assumed: the memo does not give the register length; 5 bits give a 31-bit period
    # (6.2 s at 0.2 s per bit), long enough to excite the short-period and Dutch-roll bands.
    register_bits: 5
    initial_state: 1

cases:
  - {id: "19-01", table4: "#19-01", surface: elevator, input: "doublet", amplitude_deg: +4.0, pulse_width_s: 0.55}
  - {id: "19-02", table4: "#19-02", surface: elevator, input: "doublet", amplitude_deg: -4.0, pulse_width_s: 0.55}
  - {id: "23-01", table4: "#23-01", surface: elevator, input: "doublet", amplitude_deg: +4.0, pulse_width_s: 0.55}
  - {id: "19-03", table4: "#19-03", surface: elevator, input: "3211", amplitude_deg: +3.0, pulse_width_s: 0.30}
  - {id: "19-04", table4: "#19-04", surface: elevator, input: "3211", amplitude_deg: -3.0, pulse_width_s: 0.30}
  - {id: "23-02", table4: "#23-02", surface: elevator, input: "3211", amplitude_deg: +3.0, pulse_width_s: 0.30}
  - {id: "19-05", table4: "#19-05", surface: elevator, input: "mseq", amplitude_deg: +2.0, pulse_width_s: 0.20, duration_s: 25.0}
  - {id: "19-06", table4: "#19-06", surface: elevator, input: "mseq", amplitude_deg: -2.0, pulse_width_s: 0.20, duration_s: 25.0}
  - {id: "20-09", table4: "#20-09", surface: elevator, input: "mseq", amplitude_deg: +2.0, pulse_width_s: 0.20, duration_s: 25.0}
  - {id: "23-03", table4: "#23-03", surface: elevator, input: "mseq", amplitude_deg: +2.0, pulse_width_s: 0.20, duration_s: 25.0}
  - {id: "20-01", table4: "#20-01", surface: rudder, input: "doublet", amplitude_deg: -2.0, pulse_width_s: 0.44}
  - {id: "20-02", table4: "#20-02", surface: rudder, input: "doublet", amplitude_deg: +2.0, pulse_width_s: 0.44}
  - {id: "23-04", table4: "#23-04", surface: rudder, input: "doublet", amplitude_deg: -2.0, pulse_width_s: 0.44}
  - {id: "20-03", table4: "#20-03", surface: rudder, input: "3211", amplitude_deg: +1.5, pulse_width_s: 0.22}
  - {id: "20-04", table4: "#20-04", surface: rudder, input: "3211", amplitude_deg: -1.5, pulse_width_s: 0.22}
  - {id: "20-05", table4: "#20-05", surface: rudder, input: "3211", amplitude_deg: +1.5, pulse_width_s: 0.22}
  - {id: "20-06", table4: "#20-06", surface: rudder, input: "3211", amplitude_deg: -1.5, pulse_width_s: 0.22}
  - {id: "23-05", table4: "#23-05", surface: rudder, input: "3211", amplitude_deg: +1.5, pulse_width_s: 0.22}
  - {id: "23-06", table4: "#23-06", surface: rudder, input: "mseq", amplitude_deg: +1.5, pulse_width_s: 0.22, duration_s: 25.0}
  - {id: "20-07", table4: "#20-07", surface: aileron, input: "doublet", amplitude_deg: +2.0, pulse_width_s: 0.22}
  - {id: "20-08", table4: "#20-08", surface: aileron, input: "doublet", amplitude_deg: -2.0, pulse_width_s: 0.22}
  # Static tests. The fixed-wind cases show the control OFF -> ON transient of fig. 16. The memo
  # does not give how long the control was OFF; assumed 11 s (1 -> 12 s), so that the free motion
  # gets the same 0.2-2 Hz measure over a window of its own (q_off_rms, >= 10 s) as the settled
  # motion with the control ON (from 15 s to the end at 27 s: 12 s). Finding 1 compares the two.
  - {id: "21-1", table4: "#21-1(F)", input: hold, wind_mps: 30.0, sas_off_s: 1.0, sas_on_s: 12.0, duration_s: 27.0}
  - {id: "21-2", table4: "#21-2(F)", input: hold, wind_mps: 35.0, sas_off_s: 1.0, sas_on_s: 12.0, duration_s: 27.0}
  - {id: "21-3", table4: "#21-3(F)", input: hold, wind_mps: 40.0, sas_off_s: 1.0, sas_on_s: 12.0, duration_s: 27.0}
  # alpha-sweep: wind lowered gradually (sec. 3.2 (1)); assumed 0.4 m/s^2 over 26 s.
  - {id: "21-4", table4: "#21-4F", input: alpha_sweep, wind_mps: 40.4, wind_end_mps: 30.0, ramp_start_s: 2.0, ramp_duration_s: 26.0, duration_s: 30.0}
  - {id: "22-1", table4: "#22-1F", input: alpha_sweep, wind_mps: 40.4, wind_end_mps: 30.0, ramp_start_s: 2.0, ramp_duration_s: 26.0, duration_s: 30.0}
  - {id: "22-2", table4: "#22-2F", input: alpha_sweep, wind_mps: 40.4, wind_end_mps: 30.0, ramp_start_s: 2.0, ramp_duration_s: 26.0, duration_s: 30.0}
