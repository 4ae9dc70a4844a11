# Seed 004's short-range link inside a formation (Fig. 1): the master sends its position and
# velocity to each follower (flight-ground --relay-from, flight-sitl --formation-link). A radio
# of a few metres: 5 ms constant plus an exponential 5 ms of delay, 2 % of the messages lost.
link:
  latency_s: 0.005
  latency_exp_mean_s: 0.005
  loss: 0.02
  fifo: true
