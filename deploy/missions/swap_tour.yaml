# Hot-swap through every ordered pair of the four quadrotor controllers, first hovering at 1 m,
# then while flying circles at full speed (0.5 m radius, 0.52 m/s). Each swap: a 0.5 s shadow run,
# the switch, a 3 s watched window (flightd.yaml, swap:). The order is a closed walk through all
# twelve ordered pairs (P pid_cascade, L lqr, S state_feedback_observer, F lpf_pid):
#   P -> L -> S -> P -> S -> L -> P -> F -> L -> F -> S -> F -> P
# swap_params paths are relative to this file. The observer
# design here is the bandwidth-ratio one (seed 001's rule), whose position loop is faster than
# the paper's printed gains.
name: swap_tour
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, name: hover, duration_s: 3}
  - {type: hover, name: hover_lqr, duration_s: 4, swap: lqr}
  - {type: hover, name: hover_sfo, duration_s: 4, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml}
  - {type: hover, name: hover_pid, duration_s: 4, swap: pid_cascade}
  - {type: hover, name: hover_sfo2, duration_s: 4, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml}
  - {type: hover, name: hover_lqr2, duration_s: 4, swap: lqr}
  - {type: hover, name: hover_pid2, duration_s: 4, swap: pid_cascade}
  - {type: hover, name: hover_lpf, duration_s: 4, swap: lpf_pid}
  - {type: hover, name: hover_lqr3, duration_s: 4, swap: lqr}
  - {type: hover, name: hover_lpf2, duration_s: 4, swap: lpf_pid}
  - {type: hover, name: hover_sfo3, duration_s: 4, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml}
  - {type: hover, name: hover_lpf3, duration_s: 4, swap: lpf_pid}
  - {type: hover, name: hover_pid3, duration_s: 4, swap: pid_cascade}
  - {type: circle, name: circle_lqr, radius_m: 0.5, period_s: 6, laps: 2, swap: lqr, swap_after_s: 7}
  - {type: circle, name: circle_sfo, radius_m: 0.5, period_s: 6, laps: 2, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml, swap_after_s: 7}
  - {type: circle, name: circle_pid, radius_m: 0.5, period_s: 6, laps: 2, swap: pid_cascade, swap_after_s: 7}
  - {type: circle, name: circle_sfo2, radius_m: 0.5, period_s: 6, laps: 2, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml, swap_after_s: 7}
  - {type: circle, name: circle_lqr2, radius_m: 0.5, period_s: 6, laps: 2, swap: lqr, swap_after_s: 7}
  - {type: circle, name: circle_pid2, radius_m: 0.5, period_s: 6, laps: 2, swap: pid_cascade, swap_after_s: 7}
  - {type: circle, name: circle_lpf, radius_m: 0.5, period_s: 6, laps: 2, swap: lpf_pid, swap_after_s: 7}
  - {type: circle, name: circle_lqr3, radius_m: 0.5, period_s: 6, laps: 2, swap: lqr, swap_after_s: 7}
  - {type: circle, name: circle_lpf2, radius_m: 0.5, period_s: 6, laps: 2, swap: lpf_pid, swap_after_s: 7}
  - {type: circle, name: circle_sfo3, radius_m: 0.5, period_s: 6, laps: 2, swap: state_feedback_observer, swap_params: ../../plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml, swap_after_s: 7}
  - {type: circle, name: circle_lpf3, radius_m: 0.5, period_s: 6, laps: 2, swap: lpf_pid, swap_after_s: 7}
  - {type: circle, name: circle_pid3, radius_m: 0.5, period_s: 6, laps: 2, swap: pid_cascade, swap_after_s: 7}
  - {type: hover, name: settle, duration_s: 3}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
