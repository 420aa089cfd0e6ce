# Default parameter dispersions for `wtsim montecarlo` (format: sim/analysis/dispersions.hpp).
# Every key is a key path of the default configuration (config/table4.yaml and its includes);
# tests/sim/analysis/dispersions_test.cpp loads this file against it and loads the scenario of
# drawn samples.
#
# Forms used here, and why:
#   normal {sigma_pct: p, truncate_sigma: 3}  an estimate most likely near right, whose error has
#       a 2-sigma band of 2p %; the truncation at 3 sigma keeps every draw inside +-3p % (a sign
#       never flips, a derivative never leaves its physical sign) at the cost of 0.27 % of the tail.
#       A uniform of the same half-width (+-2p %) would say that the estimate carries no
#       information inside the band (as likely at its edge as at its centre): too pessimistic for
#       a value chosen by reasoning, and its hard edge would be as arbitrary as the band.
#   uniform {pct: p}  a value set to within a tolerance (a pretension set by a gauge reading, a
#       rounded figure), equally likely anywhere inside it.
#   lognormal {sigma_pct: p}  a positive quantity known to within a factor (noise densities,
#       time constants, damping): the median the nominal, never <= 0.
# One sensor is one piece of hardware however it is read: a FOG figure is one group over every
# variant that models the OFG-3 (one draw for all), so that IMU variants compared in one sample
# fly the same gyro.
dispersions:
  # ---- Aerodynamics: damping (rate) derivatives, +-20 % (2 sigma) -------------------------------
  # Assumed, because config/aero.yaml's derivatives are themselves assumed (the memo gives none)
  # and rate derivatives are the least certain of all: estimated, not measured, with no
  # forced-oscillation test of this model. +-20 % at 2 sigma (sigma 10 %), truncated at 3 sigma
  # (+-30 %). Each independent: different axes, different flow physics.
  - key: aero.derivatives.Cm_q
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.Cm_alphadot
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.CL_q
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.CL_alphadot
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.Cl_p
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.Cl_r
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.Cn_p
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.Cn_r
    normal: {sigma_pct: 10, truncate_sigma: 3}
  - key: aero.derivatives.CY_r
    normal: {sigma_pct: 10, truncate_sigma: 3}
  # ---- Aerodynamics: static and control derivatives, +-10 % (2 sigma) ------------------------
  # Assumed, because these too are chosen, not measured (aero.yaml); static and control
  # derivatives come out of a static force test or a slender-body estimate within about half the
  # rate derivatives' spread: +-10 % at 2 sigma (sigma 5 %), truncated at 3 sigma (+-15 %).
  - key: aero.derivatives.CL_alpha
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cm_alpha
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.CY_beta
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cl_beta
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cn_beta
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.CL_de
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cm_de
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cl_da
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.Cn_dr
    normal: {sigma_pct: 5, truncate_sigma: 3}
  - key: aero.derivatives.CY_dr
    normal: {sigma_pct: 5, truncate_sigma: 3}
  # Assumed: the tunnel runs at atmospheric pressure and ambient temperature (aero.yaml takes ISA
  # sea level). 0-30 C against ISA's 15 C is -5 %..+5.5 % in density, the weather's +-2 % of
  # pressure adds to it: uniform +-5 % about 1.225 kg/m^3.
  - key: aero.air_density_kg_m3
    uniform: {pct: 5}
  # ---- Mass properties --------------------------------------------------------------------------
  # Memo sec. 1: "about 30 kg", a rounded figure: uniform +-3 % (+-0.9 kg).
  - key: airframe.mass_kg
    uniform: {pct: 3}
  # Assumed: the moments of inertia are estimates (airframe.yaml) whose error is mostly one scale
  # (where the mass sits along the fuselage), so one draw scales all three; that also keeps the
  # triangle inequality Ixx + Iyy >= Izz (19.4 against 19.0) that the loader checks, which
  # independent draws of a few % would break. +-6 % at 2 sigma, truncated at 3 sigma.
  - id: inertia
    keys: [airframe.inertia_kg_m2.Ixx, airframe.inertia_kg_m2.Iyy, airframe.inertia_kg_m2.Izz]
    normal: {sigma_pct: 3, truncate_sigma: 3}
  # ---- The cable mount (config/rig.yaml) -------------------------------------------------------
  # Assumed: a pretension set by a tension gauge and a turnbuckle holds to about +-10 % over a
  # test day (the cable creeps and the tunnel warms); set to a tolerance, so uniform. The rear
  # cable the same, independently (its own turnbuckle).
  - key: cables.front.pretension_N
    uniform: {pct: 10}
  - key: cables.rear.pretension_N
    uniform: {pct: 10}
  # Assumed: the stiffness is the in-line spring's rate (rig.yaml); +-10 % is the rate tolerance
  # commonly quoted for stock coil springs. Uniform: a tolerance band, each spring its own.
  - key: cables.front.stiffness_N_m
    uniform: {pct: 10}
  - key: cables.rear.stiffness_N_m
    uniform: {pct: 10}
  # Assumed: the spring's hysteresis damping (rig.yaml's 20 N s/m) is a guess known to within a
  # factor of about 1.5 to 2: lognormal, sigma ln(1.5).
  - key: cables.front.damping_N_s_m
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  - key: cables.rear.damping_N_s_m
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  # Assumed (rig.yaml: 0.3 % assumed for a large closed-circuit tunnel): known to within a factor
  # of 1.5; lognormal keeps it positive.
  - key: tunnel.turbulence.intensity_pct
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  # ---- Servos (config/actuators.yaml) ------------------------------------------------------------
  # Assumed, because the 20 ms lag is itself assumed for model-aircraft servos of the period:
  # within a factor 1.3 (lognormal, sigma ln 1.3), each servo its own.
  - key: actuators.elevator.time_constant_s
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  - key: actuators.aileron.time_constant_s
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  - key: actuators.rudder.time_constant_s
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  # ---- FOG-IMU, memo Table 2 (config/sensors.yaml) ---------------------------------------------
  # Zero-point drift +-10 deg/h (Table 2) is the Gauss-Markov sigma 0.00278 deg/s of every OFG-3
  # variant. Table 2 does not say whether +-10 deg/h is 1 sigma or a bound, nor at which
  # temperature: assumed known to within a factor 1.5 (lognormal, sigma ln 1.5, truncated at
  # 2 sigma: x0.44..x2.25). One group per axis over the six variants that model the OFG-3.
  - id: fog_drift_x
    keys:
      - imus.fog_analog.gyro.stages[1].gauss_markov.sigma_deg_s[0]
      - imus.fog_analog_eq15.gyro.stages[1].gauss_markov.sigma_deg_s[0]
      - imus.fog_digital.gyro.stages[1].gauss_markov.sigma_deg_s[0]
      - imus.fog_14bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[0]
      - imus.fog_14bit_5ms.gyro.stages[1].gauss_markov.sigma_deg_s[0]
      - imus.fog_8bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[0]
    lognormal: {sigma_pct: 50, truncate_sigma: 2}
  - id: fog_drift_y
    keys:
      - imus.fog_analog.gyro.stages[1].gauss_markov.sigma_deg_s[1]
      - imus.fog_analog_eq15.gyro.stages[1].gauss_markov.sigma_deg_s[1]
      - imus.fog_digital.gyro.stages[1].gauss_markov.sigma_deg_s[1]
      - imus.fog_14bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[1]
      - imus.fog_14bit_5ms.gyro.stages[1].gauss_markov.sigma_deg_s[1]
      - imus.fog_8bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[1]
    lognormal: {sigma_pct: 50, truncate_sigma: 2}
  - id: fog_drift_z
    keys:
      - imus.fog_analog.gyro.stages[1].gauss_markov.sigma_deg_s[2]
      - imus.fog_analog_eq15.gyro.stages[1].gauss_markov.sigma_deg_s[2]
      - imus.fog_digital.gyro.stages[1].gauss_markov.sigma_deg_s[2]
      - imus.fog_14bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[2]
      - imus.fog_14bit_5ms.gyro.stages[1].gauss_markov.sigma_deg_s[2]
      - imus.fog_8bit_1ms.gyro.stages[1].gauss_markov.sigma_deg_s[2]
    lognormal: {sigma_pct: 50, truncate_sigma: 2}
  # Linearity +-1 %FS at 30 C (Table 2), the error model's nonlinearity_pct_fs 1.0. Assumed: the
  # tunnel is not at 30 C and the figure is a specification limit, so the actual nonlinearity is
  # anywhere in 0.5-1.5 %FS (uniform, absolute: the same value for every variant).
  - id: fog_nonlinearity
    keys:
      - imus.fog_analog.gyro.stages[1].nonlinearity_pct_fs
      - imus.fog_analog_eq15.gyro.stages[1].nonlinearity_pct_fs
      - imus.fog_digital.gyro.stages[1].nonlinearity_pct_fs
      - imus.fog_14bit_1ms.gyro.stages[1].nonlinearity_pct_fs
      - imus.fog_14bit_5ms.gyro.stages[1].nonlinearity_pct_fs
      - imus.fog_8bit_1ms.gyro.stages[1].nonlinearity_pct_fs
    uniform: {low: 0.5, high: 1.5}
  # Scale factor: Table 2's nominal +-5 V per +-100 deg/s, calibrated as Table 3's 0.0527,
  # -0.0509, 0.0504 V/(deg/s), which the computer's compensation keeps; the D/A sensitivity below
  # is the gyro's true output. Assumed: the open-loop OFG-3's scale factor moves with source power
  # and modulation depth between the calibration and a run by half the 1 %FS linearity figure
  # (sigma 0.5 %, truncated at 3 sigma). The analog variants only: the digital output's scale
  # factor is no key of the config.
  - id: fog_scale_factor_x
    keys:
      - imus.fog_analog.gyro.stages[2].dac.sensitivities_V_per_deg_s[0]
      - imus.fog_analog_eq15.gyro.stages[2].dac.sensitivities_V_per_deg_s[0]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[0]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[0]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[0]
    normal: {sigma_pct: 0.5, truncate_sigma: 3}
  - id: fog_scale_factor_y
    keys:
      - imus.fog_analog.gyro.stages[2].dac.sensitivities_V_per_deg_s[1]
      - imus.fog_analog_eq15.gyro.stages[2].dac.sensitivities_V_per_deg_s[1]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[1]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[1]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[1]
    normal: {sigma_pct: 0.5, truncate_sigma: 3}
  - id: fog_scale_factor_z
    keys:
      - imus.fog_analog.gyro.stages[2].dac.sensitivities_V_per_deg_s[2]
      - imus.fog_analog_eq15.gyro.stages[2].dac.sensitivities_V_per_deg_s[2]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[2]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[2]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.sensitivities_V_per_deg_s[2]
    normal: {sigma_pct: 0.5, truncate_sigma: 3}
  # Bias: the D/A offsets Delta of Table 3 (0.426, 0.177, 0.192 V), which the compensation
  # removes as calibrated. Assumed: between the calibration and a run the offset moves by the
  # size of Table 2's zero-point drift, 10 deg/h = 0.00278 deg/s x 0.0527 V/(deg/s) = 1.5e-4 V
  # (1 sigma, absolute: the same offset added in every variant).
  - id: fog_bias_x
    keys:
      - imus.fog_analog.gyro.stages[2].dac.offset_V[0]
      - imus.fog_analog_eq15.gyro.stages[2].dac.offset_V[0]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.offset_V[0]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.offset_V[0]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.offset_V[0]
    normal: {sigma: 1.5e-4, truncate_sigma: 3}
  - id: fog_bias_y
    keys:
      - imus.fog_analog.gyro.stages[2].dac.offset_V[1]
      - imus.fog_analog_eq15.gyro.stages[2].dac.offset_V[1]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.offset_V[1]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.offset_V[1]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.offset_V[1]
    normal: {sigma: 1.5e-4, truncate_sigma: 3}
  - id: fog_bias_z
    keys:
      - imus.fog_analog.gyro.stages[2].dac.offset_V[2]
      - imus.fog_analog_eq15.gyro.stages[2].dac.offset_V[2]
      - imus.fog_14bit_1ms.gyro.stages[2].dac.offset_V[2]
      - imus.fog_14bit_5ms.gyro.stages[2].dac.offset_V[2]
      - imus.fog_8bit_1ms.gyro.stages[2].dac.offset_V[2]
    normal: {sigma: 1.5e-4, truncate_sigma: 3}
  # Noise: the detector noise 4.0e-10 W/rtHz (sensors.yaml; the memo gives no optics, so it is
  # assumed, chosen for about 0.005 deg/s/rtHz): assumed known to within a factor 1.5.
  - id: fog_detector_noise
    keys:
      - imus.fog_analog.gyro.stages[0].detector_noise_W_rtHz
      - imus.fog_analog_eq15.gyro.stages[0].detector_noise_W_rtHz
      - imus.fog_digital.gyro.stages[0].detector_noise_W_rtHz
      - imus.fog_14bit_1ms.gyro.stages[0].detector_noise_W_rtHz
      - imus.fog_14bit_5ms.gyro.stages[0].detector_noise_W_rtHz
      - imus.fog_8bit_1ms.gyro.stages[0].detector_noise_W_rtHz
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  # ---- The conventional IMU's gyros (sensors.yaml: QRS11-class figures, partly assumed) ----------
  # Noise density 0.0071 deg/s/rtHz from a datasheet bound quoted from memory: within a factor 1.3.
  # The bias sigma 0.1 deg/s, picked from a 0.05-0.25 deg/s range: within a factor 1.5.
  - key: imus.conventional.gyro.stages[0].noise_density_deg_s_per_rtHz[0]
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  - key: imus.conventional.gyro.stages[0].noise_density_deg_s_per_rtHz[1]
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  - key: imus.conventional.gyro.stages[0].noise_density_deg_s_per_rtHz[2]
    lognormal: {sigma_pct: 30, truncate_sigma: 3}
  - key: imus.conventional.gyro.stages[0].gauss_markov.sigma_deg_s[0]
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  - key: imus.conventional.gyro.stages[0].gauss_markov.sigma_deg_s[1]
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
  - key: imus.conventional.gyro.stages[0].gauss_markov.sigma_deg_s[2]
    lognormal: {sigma_pct: 50, truncate_sigma: 3}
