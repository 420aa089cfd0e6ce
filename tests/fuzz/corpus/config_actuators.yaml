# Control-surface servos (PWM-driven, memo fig. 3). Assumed: model-aircraft class servos of the
# period; the memo gives no figures.
actuators:
  elevator: {time_constant_s: 0.02, rate_limit_deg_s: 300.0, limit_deg: 20.0}
  aileron:  {time_constant_s: 0.02, rate_limit_deg_s: 300.0, limit_deg: 20.0}
  rudder:   {time_constant_s: 0.02, rate_limit_deg_s: 300.0, limit_deg: 20.0}
