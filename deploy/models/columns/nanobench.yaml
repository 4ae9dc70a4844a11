# Column map of the NanoBench Crazyflie flights (../shared/data/nanobench/*.csv) for flight-fit.
# Vicon pose and velocity in the world frame (z up), quaternion stored x, y, z, w; body rates from
# Vicon. Commands are PWM (0..65535), mapped to rotor speed with Förster 2015's linear fit
# w = 0.04076521 PWM + 380.8359 rad/s. The model's "x" layout counts rotors counter-clockwise from
# front-right; the Crazyflie numbers M1 front-right, then clockwise: so rotors 1..4 are M1, M4, M3, M2.
time: {column: t, scale: 1.0}
position: {columns: [px, py, pz]}
orientation: {columns: [qx, qy, qz, qw], order: xyzw}
velocity: {columns: [vx, vy, vz]}
body_rates: {columns: [wx_vicon, wy_vicon, wz_vicon]}
commands: {columns: [motor_motor_m1, motor_motor_m4, motor_motor_m3, motor_motor_m2], gain: 0.04076521, offset: 380.8359}
# The IMU and the battery, for the force and rate channels and the battery model (the logger
# writes specific force in g, body rates in rad/s).
accelerometer: {columns: [imu_acc_x, imu_acc_y, imu_acc_z], scale: 9.80665}
gyro: {columns: [imu_gyro_x, imu_gyro_y, imu_gyro_z]}
battery_voltage: {column: pwr_pm_vbat}
