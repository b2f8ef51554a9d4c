# H6-5 (Sec. 6.3.4, Figs 6.9, 6.10): 20 N with a rigid plate on a surface misoriented by 5 deg about
# each axis of the user's surface frame {C} (its normal rpy(5, 5, 5 deg) z = [0.0941, -0.0793, 0.9924],
# 7.07 deg off z_C). The tool: a 15 x 15 cm plexiglass plate at the tool point, normal along tool x;
# the plant's contact: its four corners (environment.surface.points, tool axes), each a spring of
# 2500 N/m (the four: the thesis' conservative k_e = 10^4 N/m, D.3) with mu 0.25 against the plane,
# their moments about the tool point in the wrench (rt_contact_wrench). Torque-controlled rotations
# (desired 0) let the plate align with the real surface: the torques decay, the 20 N stays. Measured:
# the peak 1.27 N m, 2.4 s after contact, below half 9.9 s after it and a quarter after 11.0 s (the
# rotation's own pace b theta / |N| ~ 48 x 0.09 rad / 1.2 N m = 3.5 s; the wrists' uncompensated stick-slip
# (Table B-5) the rest: without joint friction 2.9 s and 3.4 s).
# The Chapter 6 controller (D.0): modified AHIC, kp 400, kv 40, no friction compensation, 7.81 Hz JR3;
# at 1 kHz: the rotations' torque impedance (b / m = 857 1/s) needs a period below 2 m / b = 2.3 ms for
# the target's explicit integration (Table 5-2; at 200 Hz it diverges at first contact), and the
# thesis' control law ran as fast as the SGI allowed, 1.4 ms on average (E.2.1).
scenario: ch6-misoriented
description: H6-5, 20 N with a rigid plate on a surface 5 deg off about each axis, rotations torque-controlled at 0
task: ch6-misoriented.pptf
# a configuration with the tool x axis straight down (tool axes [[0, 1, 0], [0, 0, -1], [-1, 0, 0]] rotated
# 255 deg about z), joints at least 42 deg inside their limits, sigma_min(J) 0.21: found by damped
# least squares with the limits' centring in the null space (the isotropic pose's tool x is near
# horizontal and turning it down in 5 s drives joint 4 to its limit)
initial: {q_deg: [-27.24, -65.53, 127.41, 60.38, -1.39, 124.48, -76.25]}
cframe: {origin: tool, offset: [0, 0, -0.15], rpy_deg: [0, 0, 0]}   # z_C up, the surface 15 cm below
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0.09409, -0.079257, 0.992404], stiffness: 2500, friction: 0.25,
            points: [[0, 0.075, 0.075], [0, -0.075, 0.075], [0, -0.075, -0.075], [0, 0.075, -0.075]]}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81"}
controller: {mode: modified, rate_hz: 1000, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
measure: [plate]
plot: force
