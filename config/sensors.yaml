# Sensor variants, selectable by name with --imu. Each has four measurement chains: the IMU's
# gyros and accelerometers, the vertical gyro (pitch and roll attitude) and the ground 3-D
# position measurement (memo fig. 3).
imus:
  ideal:
    description: truth with no delay, the reference every variant is compared with
    gyro: {type: ideal}
    accel: {type: ideal}
    vertical_gyro: {type: ideal}
    position: {type: ideal}
