# Seed 001's design rule instead of its printed gains: each translational loop three times slower
# than the loop inside it, starting from the attitude poles (about 6 rad/s). Velocity loop
# 6/3 = 2 rad/s: |C_xdot| = 2 / g = 0.2; position loop 2/3 = 0.67 rad/s: C_x = 0.67.
# The vertical PI keeps the paper's values (its loop is already about 2.3 rad/s).
position: {c_xdot: -0.2, c_ydot: 0.2, c_x: 0.67, c_y: 0.67}
