# Default vehicle: the quadcopter of seed 001 (Table I). One format for the simulator, the
# controllers' design and the tools; every key is optional and defaults to these values.
# Frames: world ENU (z up), body FLU. Layout "plus": rotor 1 on +x, 2 on +y, 3 on -x, 4 on -y;
# rotors 1 and 3 turn so that their reaction torque is +z.
name: seed001_quadcopter
description: Alonso Garcia et al., Table I (m, L, J, k_th, k_d); motor lag and speed limits are ours
mass_kg: 0.996
gravity_mps2: 9.81
arm_length_m: 0.225
inertia_kgm2: [0.01073, 0.01073, 0.02135]
k_thrust: 1.32922e-5          # N s^2/rad^2  (F = k_th w^2, eq. 1)
k_drag: 9.39741e-7            # N m s^2/rad^2 (tau = k_d w^2, eq. 2)
motor_time_constant_s: 0.02   # first-order rotor speed response (not in the paper)
rotor_speed_min_radps: 100    # idle while armed
rotor_speed_max_radps: 900    # hover is 429 rad/s
rotor_count: 4
layout: plus
