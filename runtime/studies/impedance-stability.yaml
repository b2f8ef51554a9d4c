# Fig. 6.2 (Sec. 6.3.1.1, THESIS-SPEC D.1): the impedance loop (6.3.7) with the sensor loop's delay
# 2 T_s at the AHIC's T_s = 5 ms, simulated over an (omega_n, xi) grid and classified from the
# simulation, against the complete Routh region of (6.3.8); the plot also draws the thesis' (6.3.9).
# Grid: xi 0.1 .. 3 (the figure's range is not given, Q-41; 3 takes in the overdamped designs) and
# omega_n 5 .. 250 rad/s (past the (6.3.9) curves' crossing at xi = 0.5, omega_n = 200 rad/s).
# Runs of 20 s (4000 periods: the slowest mode kept, xi = 0.1 at 5 rad/s, decays as e^{-0.5 t}),
# 10 steps per T_s (the O(h^2) integration's error is far below the grid's spacing). Each point also
# simulates the digital loop (the law every T_s on measurements 2 T_s old, held: delay_samples 2).
study: impedance-stability
description: stability of the sampled impedance loop (6.3.7), T_s = 5 ms, simulated vs the Routh region
point: impedance-stability
set: {T_s: 0.005, duration_s: 20, substeps: 10, delay_samples: 2}
grid:
  xi: {start: 0.1, stop: 3.0, num: 30}
  omega_n: {start: 5, stop: 250, num: 50}
report: impedance-stability
