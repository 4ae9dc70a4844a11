# Seed 000's speed loop as printed: Ziegler-Nichols from Kcr = 0.4, Tcr = 2.5, with the paper's
# position gains Kpp 0.7, Tip 2.3, Tdp 0.28. Flies the default vehicle, with more overshoot.
position: {kp: 0.7, ti_s: 2.3, td_s: 0.28}
speed: {kcr: 0.4, tcr: 2.5}
