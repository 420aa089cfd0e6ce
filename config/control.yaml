# The control computer and the SAS law (controllers/sas.hpp gives the equations).
computer:
  # Assumed: the memo does not give the control computer's period; 5 ms matches the FOG-IMU's
  # analog update period and the 200 Hz record.
  period_s: 0.005
  output_delay_s: 0.0    # assumed: computation finishes within the sample
  # Assumed: the servo PWM commands (fig. 3) resolve 10 bits over each surface's +-limit
  # (about 1 us in a 1 ms pulse range): 0.04 deg steps at +-20 deg.
  command_bits: 10
sas:
  # Optional, not set here: enabled (default true, the rig as the memo flew it). false: the SAS
  # never engages, the control computer holds the initial deflections for the whole run and the
  # cases' sas_off_s / sas_on_s / reengage_after_s are ignored (each run's message says so).
  # Required false with initial_state.from: given (a given state has no trim to work about).
  # Gains carry their signs (see aero.yaml's control-derivative signs). Designed on the linear
  # model (sim/linearize.cpp) with an ideal IMU by a bounded random search that maximised the
  # smallest damping ratio of the governed modes at 30, 35 and 40 m/s; docs/defaults.md "SAS design" gives
  # the closed-loop modes they achieve. The trim schedule (controllers/sas.hpp) carries the
  # quasi-static part, so the lift loop only corrects residual height errors.
  pitch: {k_rate_s: 0.37, k_attitude: 0.29}     # elevator per pitch rate [rad/(rad/s)], per theta error
  roll:  {k_rate_s: -0.20, k_attitude: -1.5}    # aileron
  yaw:   {k_rate_s: 0.47, k_attitude: 0.17}     # rudder
  lift:                                          # z error -> theta command (floats the model)
    k_p_rad_m: 0.010
    k_i_rad_m_s: 0.50
    cmd_limit_deg: 8.0
  lateral:                                       # y error -> phi command; the front cable is
    k_p_rad_m: 0.0                               # clamped, so y needs no position loop (0 = off)
    k_i_rad_m_s: 0.0
    cmd_limit_deg: 10.0
