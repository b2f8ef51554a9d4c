# Sec. 6.3.1.3 (H6-2, H6-3; THESIS-SPEC D.3): the force-controlled axis' m^d, b^d against the force
# response, on the Chapter 6 test case ch6-force-tracking (its m1600-b8000 variant, whose task is the
# file's own: segments 2 (approach, press 20 N) and 3 (slide) carry the force axis' m, b, set together). m from the thesis' force-axis designs (5.7, 22.8, 253, 400, 1600 kg: D.3), b from 477 to
# 8000 N s/m (its b = 2 sqrt(10^4 m) pairs: 5.7/477, 22.8/955, 253/3180, 400/4000, 1600/8000).
study: impedance-selection
description: force-axis m/b choices on the Fig. 6.4 test case (ch6-force-tracking)
scenario: ch6-force-tracking
variants: [m1600-b8000]
grid:
  task.segments.2.M.z,task.segments.3.M.z: [5.7, 22.8, 253, 400, 1600]
  task.segments.2.B.z,task.segments.3.B.z: [477, 955, 3180, 4000, 8000]
collect:
  desired_force_n: runs.m1600-b8000.desired_force_n
  first_contact_s: runs.m1600-b8000.first_contact_s
  response_time_s: runs.m1600-b8000.response_time_s
  expected_response_time_s: runs.m1600-b8000.expected_response_time_s
  expected_response_time_design_ke_s: runs.m1600-b8000.expected_response_time_design_ke_s
  overshoot_n: runs.m1600-b8000.overshoot_n
  static_error_n: runs.m1600-b8000.static_error_n
  sliding_max_force_error_n: runs.m1600-b8000.sliding_max_force_error_n
  sliding_std_force_n: runs.m1600-b8000.sliding_std_force_n
report: impedance-selection
