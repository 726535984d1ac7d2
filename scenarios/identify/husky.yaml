# Identification config for the BorealTC Husky A200 logs (data/borealtc-husky/):
# how their columns and units map onto the wheel model. Published constants
# from the dataset README: wheel radius 0.13 m, motor torque constant
# 0.044 N m/A, gear ratio 78.71, gearbox efficiency 0.7, bias current 0.59 A.
# Wheel 1 is the right side, wheel 2 the left.
columns:
  t: time
  tau1: curR
  tau2: curL
  omega1: velR
  omega2: velL
speed_unit: m/s            # surface speed, divided by the wheel radius
wheel_radius: 0.13
half_track: 0.28           # not used by the base parameters when m_c a = 0; kept for simulation
current_to_torque: "0.044:78.71:0.7:0.59"
unsigned_current: true     # the logged current is never negative: signed by the direction of motion
coulomb_width: 0.1         # rad/s: speeds are quantised in steps of 1/127 m/s = 0.06 rad/s
differentiator:            # 6.5 Hz samples: a short window (7 samples = 0.92 s)
  window: 7
  order: 2
segment_length: 2.0
parameters:
  H_diff:                  # h11 - h12, the inertia of the differential (turning) mode
    max: 100000            # kg m^2. The FLOORING runs pull H_diff far past any inertia: the differential
                           # torque turns the hull against the ground, not the wheels. Unbounded, the best
                           # fit ends near 160000 and other starts slide on for their whole iteration
                           # budget; at this cap the cost is 0.01 (0.5 in chi^2) above that best fit.
