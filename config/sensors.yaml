# Sensor variants, selectable by name with --imu. Each has five measurement chains: the IMU's
# gyros (`gyro`) and accelerometers (`accel`), the vertical gyro (pitch and roll attitude), the
# ground 3-D position measurement and the heading computed from VG attitude and ground data
# (memo fig. 3, sec. 4). A chain is a list of stages applied in order (models/sensors/stages.hpp);
# keys carry the chain's unit: gyro *_deg_s, accel *_g, VG and heading *_deg, position *_m,
# volts *_V after a D/A. The vertical_gyro chain may instead be {type: ahrs, ...}, an on-board AHRS
# fed by the variant's gyro, accel and heading chains (see ahrs_5ms below).
#
# Noise densities (noise_density_*_per_rtHz, noise_V_rtHz, detector_noise_W_rtHz) are IEEE Std 952's
# angle-random-walk reading: a density N [unit/sqrt(Hz)] is drawn as white noise of sigma = N/sqrt(T)
# per sample of the stage's period T, so the mean over any time tau has sigma N/sqrt(tau) whatever T.
# It is not the one-sided reading sigma = N*sqrt(fs/2) = N/sqrt(2T): a datasheet's one-sided
# spectral density N1 (a spectrum analyser's, "noise in the DC-100 Hz band = N1*sqrt(100 Hz)") is
# N = N1/sqrt(2) here.
#
# Stage keys with defaults that no variant below sets (docs/commands.md "Commands" lists them all):
# fog_phase_modulated samples_per_period (waveform samples per modulation period for the lock-in,
# 8-4096, default 32); error_model random_walk_<unit>_per_rts (bias random-walk density per axis,
# default 0) and g_sensitivity_<unit>_per_g (a q x 3 matrix of output per g, default none); a
# chain's clock: {phase_s, drift_ppm}; a computer stage's compensation: {calibration_file}.
#
# The rig's own instruments (VG, ground position, heading) are the same in every variant except
# `ideal`; they are defined once here and reused by alias.
rig_instruments:
  vertical_gyro: &rig_vg
    # Assumed: an analog vertical gyro, 0.1 V/deg over +-50 deg, 0.01 deg/rtHz noise, read by the
    # computer's 12-bit +-10 V A/D. The memo gives no VG figures.
    stages:
      - {type: error_model, noise_density_deg_per_rtHz: [0.01, 0.01], period_s: 0.005}
      - {type: output, saturation_deg: 50.0, dac: {sensitivity_V_per_deg: 0.1}}
      - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.005}
      - type: computer
        adc: {bits: 12, range_V: 10.0}
        compensation: {F_V_per_deg: [[0.1, 0.0], [0.0, 0.1]], bias_V: [0.0, 0.0]}
  position: &rig_position
    # Assumed: an optical ground tracker at 50 Hz, 1 mm noise, 0.5 mm resolution, digital.
    stages:
      - {type: error_model, noise_density_m_per_rtHz: [0.00014, 0.00014, 0.00014], period_s: 0.02}
      - {type: output, period_s: 0.02, lsb_m: 0.0005}
  heading: &rig_heading
    # Assumed: heading from the VG attitude and two tracked points, 50 Hz, 0.05 deg resolution.
    stages:
      - {type: error_model, noise_density_deg_per_rtHz: [0.007], period_s: 0.02}
      - {type: output, period_s: 0.02, lsb_deg: 0.05}
  accel_ja5: &ja5
    # JAE JA-5 servo accelerometers (memo Table 2): linearity 0.01 %FS, resolution 1 uG, range
    # +-1 G (Ax, Ay), +-2 G (Az), 10 V/G (Ax, Ay) and 5 V/G (Az), bandwidth DC-500 Hz (faster than
    # any rate here, so no lag is modelled); at the IMU, assumed 0.3 m ahead of the CM. Their A/D
    # in the computer is the 12-bit +-10 V of the rig (assumed).
    location_m: [-1.60, 0.0, 0.0]
    stages:
      - type: error_model
        nonlinearity_pct_fs: 0.01
        full_scale_g: 2.0
        noise_density_g_per_rtHz: [2.0e-7, 2.0e-7, 2.0e-7]   # assumed: 0.63 uG for 0.1 s means (N/sqrt(0.1 s)), the 1 uG class
        period_s: 0.005
      - {type: output, saturation_g: 2.0, dac: {sensitivities_V_per_g: [10.0, 10.0, 5.0]}}
      - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.005}
      - type: computer
        adc: {bits: 12, range_V: 10.0}
        compensation: {F_V_per_g: [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 5.0]], bias_V: [0, 0, 0]}

  # The on-board FOG-AHRS of the memo's future work (sec. 4, finding 5; issue 21), which replaces
  # the vertical gyro: an attitude chain of type ahrs, fed by the variant's own gyro and
  # accelerometer chains (after their whole chains) and aided in heading by the tracker above
  # (models/sensors/ahrs.hpp). The memo gives no AHRS design; assumed: a complementary filter
  # updated with the gyro (5 ms for the OFG-3's analog path, 1 ms for the remedy), on the control
  # computer's clock. Its time constant trades the two errors: the gyro's (drift b gives b tau:
  # 10 deg/h for 5 s is 0.014 deg; the 0.78 deg/s quantisation of slow motion is only caught by the
  # levelling) against the accelerometer's (an acceleration a tilts "up" by atan(a/g); the cable
  # modes' 0.5-1 Hz heave and surge are attenuated by 1/(2 pi f tau), 0.06 at 0.5 Hz for 5 s).
  # 5 s in tilt and heading: assumed, docs/physics.md "AHRS" gives the trade as flown.
  ahrs_5ms: &ahrs_5ms
    type: ahrs
    filter: complementary
    period_s: 0.005
    tilt_tau_s: 5.0
    heading_tau_s: 5.0
  ahrs_1ms: &ahrs_1ms
    type: ahrs
    filter: complementary
    period_s: 0.001
    tilt_tau_s: 5.0
    heading_tau_s: 5.0

imus:
  ideal:
    description: truth with no delay, the reference every variant is compared with
    gyro: {type: ideal}
    accel: {type: ideal}
    vertical_gyro: {type: ideal}
    position: {type: ideal}
    heading: {type: ideal}

  fog_analog:
    description: the memo's FOG-IMU (three OFG-3) through its 8-bit analog path, 5 ms update
    gyro:
      stages:
        # Appendix 1's open-loop phase-modulated FOG. Assumed optics (the memo gives none): 200 m
        # of fibre on a 4 cm coil at 0.83 um (K = 0.40 s, so +-100 deg/s stays within +-0.71 rad
        # of Sagnac phase), 2 m_p = 1.8 near the J1 maximum, 100 kHz modulation, 20 uW at the
        # detector, detector noise giving a rate density of about 0.005 deg/s/rtHz (N/(P0 J1 K)).
        - type: fog_phase_modulated
          fiber_length_m: 200.0
          coil_radius_m: 0.04
          wavelength_m: 0.83e-6
          modulation_depth_rad: 0.9
          modulation_hz: 100000.0
          source_power_W: 20.0e-6
          detector_noise_W_rtHz: 4.0e-10
          period_s: 0.005
        # Table 3: F in V per deg/s = D M; the unit-diagonal M is the input-axis misalignment
        # inside the sensor, the diagonal D the scale factors (the Y gyro reads reversed), given to
        # the D/A below. Zero-point drift
        # +-10 deg/h (Table 2) as a Gauss-Markov bias, correlation time assumed 300 s;
        # linearity +-1 %FS at 30 C (Table 2).
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.005
        # The OFG-3's analog output (sec. 3.3 (1)): 5 ms update, 8-bit D/A with sign and 7 bits of
        # magnitude over +-100 deg/s (0.78 deg/s), nominally +-5 V per +-100 deg/s (Table 2), as
        # calibrated Table 3's scale factors and offsets Delta. Assumed latency of one update
        # period: the OFG-3 averages its lock-in over an update and outputs it at the next (the
        # memo blames "the time delay from its 5 ms output update period", sec. 3.3 (2)).
        - type: output
          period_s: 0.005
          latency_s: 0.005
          bits: 8
          range_deg_s: 100.0
          coding: sign_magnitude
          saturation_deg_s: 100.0
          dac: {sensitivities_V_per_deg_s: [0.0527, -0.0509, 0.0504], offset_V: [0.426, 0.177, 0.192]}
        # Assumed: the analog lines pick up 3 uV/rtHz of environmental noise (sec. 1); no filter on
        # the control path (the memo's 50 Hz filter is on the recorder).
        - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.005}
        # The computer's 12-bit +-10 V A/D (assumed) and each gyro's scale factor and offset from
        # Table 3 (the diagonal of eq. 15; `fog_analog_eq15` applies the full matrix).
        - type: computer
          adc: {bits: 12, range_V: 10.0}
          compensation:
            F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
            bias_V: [0.426, 0.177, 0.192]
            diagonal_only: true
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  fog_analog_eq15:
    description: fog_analog with the full eq. 15 compensation of misalignment in the computer
    gyro:
      stages:
        - {type: fog_phase_modulated, fiber_length_m: 200.0, coil_radius_m: 0.04, wavelength_m: 0.83e-6, modulation_depth_rad: 0.9, modulation_hz: 100000.0, source_power_W: 20.0e-6, detector_noise_W_rtHz: 4.0e-10, period_s: 0.005}
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.005
        - {type: output, period_s: 0.005, latency_s: 0.005, bits: 8, range_deg_s: 100.0, coding: sign_magnitude, saturation_deg_s: 100.0, dac: {sensitivities_V_per_deg_s: [0.0527, -0.0509, 0.0504], offset_V: [0.426, 0.177, 0.192]}}
        - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.005}
        - type: computer
          adc: {bits: 12, range_V: 10.0}
          compensation:
            F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
            bias_V: [0.426, 0.177, 0.192]
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  fog_digital:
    description: the same FOG-IMU through its RS-232C output, 0.05 deg/s, 10 ms update
    gyro:
      stages:
        - {type: fog_phase_modulated, fiber_length_m: 200.0, coil_radius_m: 0.04, wavelength_m: 0.83e-6, modulation_depth_rad: 0.9, modulation_hz: 100000.0, source_power_W: 20.0e-6, detector_noise_W_rtHz: 4.0e-10, period_s: 0.01}
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.01
        # Table 2: digital resolution 0.05 deg/s, update 10 ms.
        - {type: output, period_s: 0.01, latency_s: 0.01, lsb_deg_s: 0.05, saturation_deg_s: 100.0}
        # Assumed frame: 8 bytes (header, three 2-byte rates, checksum) at 9600 baud, 10 bits per
        # byte: 8.3 ms from sample to arrival.
        - {type: serial, baud: 9600, bytes_per_frame: 8, bits_per_byte: 10, lsb_deg_s: 0.05}
        # The digital rates need no scale-factor compensation; the misalignment stays (as on the
        # analog path's per-channel compensation).
        - {type: computer}
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  conventional:
    description: the Tokimec TMOS-1000-class vibrating-gyro analog IMU it replaced (QRS11-class figures, partly assumed)
    gyro:
      stages:
        # The memo gives no figures (digest sec. 3: three vibrating gyros, analog output). Taken
        # from a late-1980s tactical vibrating (quartz tuning-fork) rate sensor, the Systron
        # Donner QRS10/QRS11 GyroChip, datasheet figures quoted from memory (no copy was at hand):
        # output noise <= 0.01 deg/s/rtHz over DC-100 Hz, bandwidth > 60 Hz at 90 deg of phase,
        # linearity <= 0.05 % of range. Assumed: that density is one-sided (a spectrum
        # analyser's), so N = 0.01/sqrt(2) = 0.0071 here (header; 0.1 deg/s rms in DC-100 Hz, about
        # 0.08 deg/s after the 60 Hz response); the old 0.02 was 2.8 times that (0.2 deg/s rms).
        # The response: a 2nd-order Butterworth at 60 Hz, which has its 90 deg at the cutoff, so the
        # datasheet's lower bound. The output is continuous: noise is drawn every 2.5 ms, the line's
        # step (a 200 Hz band, above the response and the datasheet's 100 Hz), not the 5 ms of
        # before, which held it in 5 ms steps. Still assumed: 0.1 deg/s bias over 60 s (the Murata
        # Gyrostar ENV-05 class drifts 3-15 deg/min, 0.05-0.25 deg/s, as measured by Borenstein and
        # Feng), 0.2 %FS linearity (worse than the QRS11's 0.05 %), 0.5 % cross-axis, +-10 V per
        # +-100 deg/s.
        - type: error_model
          matrix: [[1.0, 0.005, -0.005], [-0.005, 1.0, 0.005], [0.005, -0.005, 1.0]]
          noise_density_deg_s_per_rtHz: [0.0071, 0.0071, 0.0071]
          gauss_markov: {sigma_deg_s: [0.1, 0.1, 0.1], tau_s: [60.0, 60.0, 60.0]}
          nonlinearity_pct_fs: 0.2
          full_scale_deg_s: 100.0
          period_s: 0.0025
        - {type: output, saturation_deg_s: 100.0, dac: {sensitivity_V_per_deg_s: 0.1}}
        - type: analog
          noise_V_rtHz: 3.0e-6
          filter: {family: butterworth, order: 2, cutoff_hz: 60.0}
          period_s: 0.0025
        - type: computer
          adc: {bits: 12, range_V: 10.0}
          compensation: {F_V_per_deg_s: [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], bias_V: [0, 0, 0]}
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  table1:
    description: an IMU that just meets every line of Table 1
    gyro:
      stages:
        # Table 1: accuracy 0.1 %FS (here 0.05 % linearity and 0.02 % cross-axis), resolution
        # 0.01 deg/s (16-bit over +-100 deg/s: 0.003 deg/s), 10 V per 100 deg/s, gain within 0.1 %
        # and phase within 0.001 rad at 10 Hz: a continuous analog output (no update hold), so
        # the only sampling is the computer's own.
        - type: error_model
          matrix: [[1.0, 0.0002, 0.0], [0.0, 1.0, 0.0002], [0.0002, 0.0, 1.0]]
          noise_density_deg_s_per_rtHz: [0.0005, 0.0005, 0.0005]
          nonlinearity_pct_fs: 0.05
          full_scale_deg_s: 100.0
          period_s: 0.005
        - {type: output, saturation_deg_s: 100.0, dac: {sensitivity_V_per_deg_s: 0.1}}
        - type: computer
          adc: {bits: 16, range_V: 10.0}
          compensation: {F_V_per_deg_s: [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], bias_V: [0, 0, 0]}
    accel:
      location_m: [-1.60, 0.0, 0.0]
      stages:
        # Table 1: +-1 G (Ax, Ay), +-2 G (Az), 0.1 %FS, 1 uG resolution (24-bit A/D over +-10 V:
        # 1.2 uV, 0.12 uG at 10 V/G), 10 V/G (Ax, Ay) and 5 V/G (Az).
        - {type: error_model, nonlinearity_pct_fs: 0.01, full_scale_g: 2.0, noise_density_g_per_rtHz: [1.0e-7, 1.0e-7, 1.0e-7], period_s: 0.005}
        - {type: output, saturation_g: 2.0, dac: {sensitivities_V_per_g: [10.0, 10.0, 5.0]}}
        - type: computer
          adc: {bits: 24, range_V: 10.0}
          compensation: {F_V_per_g: [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 5.0]], bias_V: [0, 0, 0]}
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  ahrs_ideal_imu:
    description: "ideal gyros and accelerometers (at the JA-5's place) feeding the AHRS: what is left is the levelling's error under the model's own accelerations, and the tracker's"
    gyro: {type: ideal}
    accel: {type: ideal, location_m: [-1.60, 0.0, 0.0]}
    vertical_gyro: *ahrs_5ms
    position: *rig_position
    heading: *rig_heading

  ahrs_ideal_imu_at_cm:
    description: "ahrs_ideal_imu with its accelerometers at the centre of mass: no lever arm, so what is left is the cable modes' acceleration of the CM"
    extends: ahrs_ideal_imu
    set: {accel.location_m: [-1.90, 0.0, 0.0]}

  fog_ahrs:
    description: "the memo's FOG-IMU (OFG-3 analog path, JA-5 accelerometers) feeding an on-board AHRS, no vertical gyro"
    extends: fog_analog
    set: {vertical_gyro: *ahrs_5ms}

  fog_ahrs_kalman:
    description: "fog_ahrs with the AHRS's error-state Kalman filter (attitude error and gyro bias) instead of the complementary filter"
    extends: fog_analog
    set:
      vertical_gyro:
        type: ahrs
        filter: kalman
        period_s: 0.005
        kalman:
          # The rates it is fed are the 8-bit path's: their 0.78 deg/s step q is white to first
          # order, sigma = q/sqrt(12) = 0.225 deg/s per 5 ms sample, N = sigma sqrt(T) = 0.016.
          gyro_noise_deg_s_per_rtHz: 0.016
          # The drift's Gauss-Markov process (sigma 0.00278 deg/s = 10 deg/h over 300 s) as a
          # random walk of the same short-term growth: K = sigma sqrt(2/tau) = 2.3e-4.
          bias_walk_deg_s_per_rts: 2.3e-4
          attitude_sigma0_deg: 0.5        # assumed: a levelling at rest on the cables
          bias_sigma0_deg_s: 0.003        # Table 2's +-10 deg/h zero-point drift
          # Assumed: "up" from f is trusted to 0.5 deg (the cable modes' accelerations of a few
          # 0.01 g), less by 20 deg per g of | |f|/g - 1 |; the tracker's heading to 0.5 deg. Its
          # steady gain on one axis is then about N sqrt(T)/sigma = 0.0023 per update, a time
          # constant of about 2 s (wtsim stability reports the loop with it).
          gravity_sigma_deg: 0.5
          gravity_sigma_deg_per_g: 20.0
          heading_sigma_deg: 0.5

  fog_ahrs_14bit_1ms:
    description: "the memo's remedy (14-bit, 1 ms) feeding the on-board AHRS at 1 ms, no vertical gyro"
    extends: fog_14bit_1ms
    set: {vertical_gyro: *ahrs_1ms}

  fog_14bit_1ms:
    description: the memo's proposed remedy (sec. 3.3 (2)), 14-bit conversion and 1 ms update
    gyro:
      stages:
        - {type: fog_phase_modulated, fiber_length_m: 200.0, coil_radius_m: 0.04, wavelength_m: 0.83e-6, modulation_depth_rad: 0.9, modulation_hz: 100000.0, source_power_W: 20.0e-6, detector_noise_W_rtHz: 4.0e-10, period_s: 0.001}
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.001
        - {type: output, period_s: 0.001, latency_s: 0.001, bits: 14, range_deg_s: 100.0, coding: sign_magnitude, saturation_deg_s: 100.0, dac: {sensitivities_V_per_deg_s: [0.0527, -0.0509, 0.0504], offset_V: [0.426, 0.177, 0.192]}}
        - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.001}
        - type: computer
          adc: {bits: 14, range_V: 10.0}
          compensation:
            F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
            bias_V: [0.426, 0.177, 0.192]
            diagonal_only: true
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  fog_14bit_5ms:
    description: "one half of the remedy alone, 14-bit conversion at the 5 ms update of the OFG-3"
    gyro:
      stages:
        - {type: fog_phase_modulated, fiber_length_m: 200.0, coil_radius_m: 0.04, wavelength_m: 0.83e-6, modulation_depth_rad: 0.9, modulation_hz: 100000.0, source_power_W: 20.0e-6, detector_noise_W_rtHz: 4.0e-10, period_s: 0.005}
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.005
        - {type: output, period_s: 0.005, latency_s: 0.005, bits: 14, range_deg_s: 100.0, coding: sign_magnitude, saturation_deg_s: 100.0, dac: {sensitivities_V_per_deg_s: [0.0527, -0.0509, 0.0504], offset_V: [0.426, 0.177, 0.192]}}
        - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.005}
        - type: computer
          adc: {bits: 14, range_V: 10.0}
          compensation:
            F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
            bias_V: [0.426, 0.177, 0.192]
            diagonal_only: true
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading

  fog_8bit_1ms:
    description: "the other half alone, the 8-bit (sign + 7 bits) D/A updated every 1 ms"
    gyro:
      stages:
        - {type: fog_phase_modulated, fiber_length_m: 200.0, coil_radius_m: 0.04, wavelength_m: 0.83e-6, modulation_depth_rad: 0.9, modulation_hz: 100000.0, source_power_W: 20.0e-6, detector_noise_W_rtHz: 4.0e-10, period_s: 0.001}
        - type: error_model
          F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
          gauss_markov: {sigma_deg_s: [0.00278, 0.00278, 0.00278], tau_s: [300.0, 300.0, 300.0]}
          nonlinearity_pct_fs: 1.0
          full_scale_deg_s: 100.0
          period_s: 0.001
        - {type: output, period_s: 0.001, latency_s: 0.001, bits: 8, range_deg_s: 100.0, coding: sign_magnitude, saturation_deg_s: 100.0, dac: {sensitivities_V_per_deg_s: [0.0527, -0.0509, 0.0504], offset_V: [0.426, 0.177, 0.192]}}
        - {type: analog, noise_V_rtHz: 3.0e-6, period_s: 0.001}
        # fog_analog's computer, unchanged: its 12-bit +-10 V A/D (4.9 mV, 0.093 deg/s at 0.0527
        # V/(deg/s)) reads the 41 mV D/A step, so the loop sees the OFG-3's 0.78 deg/s; an 8-bit
        # A/D here (78 mV, 1.5 deg/s) would halve the sensor's resolution, not keep it.
        - type: computer
          adc: {bits: 12, range_V: 10.0}
          compensation:
            F_V_per_deg_s: [[0.0527, -0.0005, -0.0001], [-0.0006, -0.0509, -0.0001], [-0.0005, -0.0003, 0.0504]]
            bias_V: [0.426, 0.177, 0.192]
            diagonal_only: true
    accel: *ja5
    vertical_gyro: *rig_vg
    position: *rig_position
    heading: *rig_heading
