# Seed 004's path-loss run: the ground station 875 m behind the vehicle's start (the origin), a
# link budget of 18 dBm, -100 dBm sensitivity and path-loss exponent 4: the range is
# 10^(118/40) = 891 m, so the link breaks about 16 m after a reference moving away sets off.
link:
  range: {tx_power_dbm: 18, sensitivity_dbm: -100, path_loss_exponent: 4, station_m: [-875, 0, 0]}
