# The 2-DOF helicopter of seed 002 (Mohammed, Mary, Table I; values from their reference [21]).
# Read by flight-sim --plant heli2dof and lib/model/heli2dof.hpp; every key is optional and
# defaults to these values; unknown keys are errors.
# State [pitch, yaw, pitch rate, yaw rate]; inputs [Vp, Vy] (pitch and yaw motor voltages).
# Pitch 0 is the horizontal body; positive pitch raises the nose (the pitch rotor's thrust).
kind: heli2dof
name: seed002_heli2dof
description: Mohammed, Mary, Table I; voltage limits and pitch stops are ours
kp1_nm_per_v: 0.204   # pitch torque per pitch-motor volt (K_p1)
kp2_nm_per_v: 0.006   # pitch torque per yaw-motor volt (K_p2)
ky1_nm_per_v: 0.021   # yaw torque per pitch-motor volt (K_y1)
ky2_nm_per_v: 0.072   # yaw torque per yaw-motor volt (K_y2)
bp_nms: 0.800         # pitch viscous damping B_p (Table I prints N/V; as a torque per rate: N m s/rad)
by_nms: 0.318         # yaw viscous damping B_y
jp_kgm2: 0.038        # J_p
jy_kgm2: 0.043        # J_y
mass_kg: 1.387        # m
arm_m: 0.186          # l, pivot to centre of mass
gravity_mps2: 9.81
voltage_max_v: [24.0, 24.0]        # amplifier limits (ours; a Quanser bench is 24 V / 15 V)
pitch_limits_rad: [-0.7, 0.7]      # mechanical stops (ours; about +-40 degrees)
