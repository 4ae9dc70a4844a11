# Pitch and yaw steps for the 2-DOF helicopter (lib/mission/attitude_steps.hpp), and seed 002's
# pulse disturbance (amplitude 0.3, 0.1 s) on pitch once the pitch step has settled. The paper's
# steps are unit steps on its linear models; 1 rad of pitch is beyond the bench's stops (about
# 0.7 rad in deploy/models/heli2dof.yaml), so the steps here are 0.2 rad of pitch and 0.5 rad of yaw.
name: heli2dof_steps
kind: attitude_steps
duration_s: 12
steps:
  - {t_s: 0, pitch_rad: 0.0, yaw_rad: 0.0}
  - {t_s: 1, pitch_rad: 0.2}
  - {t_s: 6, yaw_rad: 0.5}
disturbance:
  - {axis: pitch, start_s: 4, duration_s: 0.1, amplitude_nm: 0.3}
