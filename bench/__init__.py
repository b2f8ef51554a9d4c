"""rdm's benchmark harness (`make bench` = `python -m bench.run`): op counts, ns per call of the
generated kernels against a naive CasADi code generation and Pinocchio's C++ algorithms on the same
robot, Python call overhead, and a scale study over synthetic serial chains. Writes bench/REPORT.md
and bench/scale.png; build products go to bench/build/."""
