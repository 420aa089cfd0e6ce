# Clock, integrator, trim and record defaults.
clock:
  tick_s: 1.0e-6          # every event time is a whole number of microseconds
integrator:
  # rk4 | arkode_erk | cvode_bdf | cvode_adams (docs/physics.md "Integrator" says why).
  # Classical RK4 at most 5 ms a step: every event interval of the default variants is one step or
  # a few; against a reference at rtol 1e-10 it stays within 5e-3 deg/s in pitch rate on every
  # Table 4 case (docs/physics.md "Integrator"), below the finest gyro LSB of any variant (14 bit, 0.012 deg/s).
  type: rk4
  max_step_s: 0.005
  rtol: 1.0e-6            # the adaptive kinds' tolerances (unused by rk4)
  atol: 1.0e-8
  max_steps: 100000
trim:
  tolerance: 1.0e-10      # max-norm of the residual [m/s^2, rad/s^2, m, rad]
  max_iterations: 200
run:
  log_rate_hz: 200.0      # time-history rows per second
  seed: 1
  imus: [conventional, fog_analog, ideal]   # the two IMUs the memo compared, and truth
  # Optional, not set here: timeout_s [s], each run's wall-clock limit (> 0; default max(60 s,
  # 10 x the case's duration_s), a run flying at about 1000 times real time); max_output_bytes,
  # the most a batch may write into runs/ (default 2147483648, 2 GiB), checked against the
  # predicted rows x columns x 16 bytes of every run before the batch starts (docs/robustness.md "Bad input").
sweep:
  # The trade study of issue 4 / memo sec. 3.3 (2): quantisation bits x update period of the
  # fog_analog gyro, flown on the elevator 3211 (#19-03) with 3 seeds each.
  case: "19-03"
  base: fog_analog
  bits: [7, 8, 10, 12, 14, 16]
  update_ms: [10, 5, 2, 1, 0.5]
  seeds: 3
