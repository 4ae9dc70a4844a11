# Crazyflie 2.1 (brushed motors), first-principles nominal model for flight-fit on the NanoBench
# flights: rigid body, thrust proportional to the squared rotor speed, no drag, no lag.
# Source of every number: J. Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter",
# BSc thesis, ETH Zurich 2015 (doi:10.3929/ethz-b-000214143):
#   mass 0.027 kg; inertia diag(1.395e-5, 1.436e-5, 2.173e-5) kg m^2; motor axis 0.046 m from the centre;
#   rotor speed w = 0.04076521 PWM + 380.8359 rad/s; thrust per rotor F = 2.130295e-11 PWM^2
#   + 1.032633e-6 PWM + 5.484560e-4 N; yaw torque 5.964552e-3 F + 1.563383e-5 N m.
# k_thrust is F / w^2 of those two maps at hover (PWM 36340, w 1862 rad/s, F = m g / 4): the
# quadratic-in-w law is exact there and off by about 10 % at the ends of the PWM range.
# k_drag = 5.964552e-3 k_thrust. The PWM-to-speed map itself is in columns/nanobench.yaml.
name: crazyflie21
description: Crazyflie 2.1 nominal model from Förster 2015 (ETH), for the NanoBench flights
mass_kg: 0.027
gravity_mps2: 9.81
arm_length_m: 0.046
inertia_kgm2: [1.395e-5, 1.436e-5, 2.173e-5]
k_thrust: 1.909e-8
k_drag: 1.139e-10
motor_time_constant_s: 0.001  # nominal: no lag (the smallest value the format accepts in practice)
rotor_speed_min_radps: 380.8
rotor_speed_max_radps: 3052.3  # PWM 65535
rotor_count: 4
layout: x
