# Hot-swap through every ordered pair of the quadrotor controllers, hovering at 1 m and then while
# flying a circle. Each swap: 0.5 s shadow run, the switch, a 3 s watched window (flightd.yaml swap:).
# pid_cascade -> lqr -> state_feedback_observer -> pid_cascade -> state_feedback_observer -> lqr -> pid_cascade
name: swap_tour
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, name: hover, duration_s: 3}
  - {type: hover, name: hover_lqr, duration_s: 4, swap: lqr}
  - {type: hover, name: hover_sfo, duration_s: 4, swap: state_feedback_observer}
  - {type: hover, name: hover_pid, duration_s: 4, swap: pid_cascade}
  - {type: hover, name: hover_sfo2, duration_s: 4, swap: state_feedback_observer}
  - {type: hover, name: hover_lqr2, duration_s: 4, swap: lqr}
  - {type: hover, name: hover_pid2, duration_s: 4, swap: pid_cascade}
  - {type: circle, name: circle_start, radius_m: 0.5, period_s: 8, laps: 4, duration_s: 40}
  - {type: hover, name: settle, duration_s: 3}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
