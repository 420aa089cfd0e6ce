# The control computer and the SAS law (controllers/sas.hpp gives the equations).
computer:
  # Assumed: the memo does not give the control computer's period; 5 ms matches the FOG-IMU's
  # analog update period and the 200 Hz record.
  period_s: 0.005
  output_delay_s: 0.0    # assumed: computation finishes within the sample
sas:
  # Gains carry their signs (see aero.yaml's control-derivative signs). Designed on the linear
  # model with an ideal IMU; README "SAS design" gives the closed-loop modes they achieve.
  pitch: {k_rate_s: 0.10, k_attitude: 0.80}     # elevator per pitch rate [rad/(rad/s)], per theta error
  roll:  {k_rate_s: -0.05, k_attitude: -0.40}   # aileron
  yaw:   {k_rate_s: 0.15, k_attitude: 0.60}     # rudder
  lift:                                          # z error -> theta command (floats the model)
    k_p_rad_m: 0.15
    k_i_rad_m_s: 0.15
    cmd_limit_deg: 8.0
  lateral:                                       # y error -> phi command
    k_p_rad_m: -0.10
    k_i_rad_m_s: -0.05
    cmd_limit_deg: 10.0
