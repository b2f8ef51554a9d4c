# Sec. 6.3.1.3 (H6-2, H6-3; THESIS-SPEC D.3): the force-controlled axis' m^d, b^d against the
# response, on the impedance-step scenario's segment 2 (a 20 N command along z of {C} onto a
# k_e = 11 000 N/m surface 5 mm ahead; kinematic plant, ideal sensor: the AHIC against the impedance
# it is given). Helper T's ch6 scenarios (the REDIESTRO test case with its filter) were not on main
# when this was written: point `scenario:` at ch6-force-tracking to run the same study there.
# m from the thesis' force-axis choices (5.7, 22.8, 253, 400, 1600 kg) and 112, b from 477 to 8000
# (its b = 2 sqrt(1e4 m) pairs lie on this grid's diagonal).
study: impedance-selection
description: force-axis m/b choices on the impedance-step approach, 5 % response time and overshoot
scenario: impedance-step
grid:
  task.segments.2.M.z: [5.7, 22.8, 112, 253, 400, 1600]
  task.segments.2.B.z: [477, 955, 2000, 4000, 8000]
collect:
  mean_force_n: runs.default.segments.2.mean_force_n
figures: impedance-selection
report: impedance-selection
