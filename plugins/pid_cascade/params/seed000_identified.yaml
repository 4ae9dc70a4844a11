# Seed 000's speed loop designed from its identified transfer functions (eq. 11-16, Tables I-II):
# the Ziegler-Nichols experiment on the model with the exact 0.7 s delay gives Kcr 0.337,
# Tcr 2.68 s (the paper measured 0.4, 2.5 s in flight), hence Kps 0.202, Tis 1.34, Tds 0.335.
# The position loop keeps this plugin's default gains. Flown in lockstep (default mission): hover
# 0.09 cm RMS, the 1 m step 19.7 % overshoot and 6.3 s to 5 % (the Z-N speed loop is lightly damped).
speed: {identified: {}}
