# Robustness of the Table 5-3 force task (5.4.3) to the friction model and the sensor noise: the
# controller's friction compensation (5.2.15) scaled 0 .. 2 times the plant's true friction (no
# compensation .. twice too much; Fig. 5.18 used 1.3) and 0 .. 2 N of white noise on each force
# channel (the JR3's resolution is of order 0.1 N; 2 N is a poor sensor), both uniform; 100 seeded
# samples (each sample's noise seeded by its own seed).
study: friction-robustness
description: Table 5-3 under friction-model error and sensor noise, original vs modified AHIC
scenario: table5-3
set: {controller.friction_compensation: true}
random:
  samples: 100
  seed: 2026
  parameters:
    controller.friction_scale: {uniform: [0, 2]}
    sensor.noise_n: {uniform: [0, 2]}
collect:
  original_max_abs_force_error_n: runs.original.max_abs_force_error_n
  modified_max_abs_force_error_n: runs.modified.max_abs_force_error_n
  original_err_60n: runs.original.segments.2.force_error_n
  original_err_80n: runs.original.segments.3.force_error_n
  original_err_40n: runs.original.segments.4.force_error_n
  modified_err_60n: runs.modified.segments.2.force_error_n
  modified_err_80n: runs.modified.segments.3.force_error_n
  modified_err_40n: runs.modified.segments.4.force_error_n
  modified_std_60n: runs.modified.segments.2.std_force_n
  original_fault: runs.original.fault
  modified_fault: runs.modified.fault
report: friction-robustness
