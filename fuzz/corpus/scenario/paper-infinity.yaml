# Paper reproduction, infinity shape (docs/equations.md section 5).
# The true plant is the paper's Table 2 upper case with wheel friction; the
# controller knows only the Table 1 nominal values and no friction.
name: paper-infinity
description: Lemniscate of Gerono, A = 1.5 m, P = 30 s; Table 2 upper plant with friction; Table 3 gains, Lambda = I
plant:
  r: 0.1
  b: 0.15
  d: 0.5
  m_c: 188
  m_w: 5
  I_zzc: 13.218
  I_zzw: 0.010
  I_yy: 0.278
  a: 0
  F_v: [0.5, 0.5]
  F_s: [1.0, 1.0]
nominal:
  m_c: 94
  m_w: 5
  I_zzc: 6.609
  I_zzw: 0.010
  I_yy: 0.139
  F_v: [0, 0]
  F_s: [0, 0]
controller:
  type: asmc
  lambda: [1, 1]
  gamma: [3, 4]
  epsilon: [0.02, 0.02]
  k_init: [15, 20]
  k_min: [10, 20]
  k_max: [20, 25]
  switching: sign
  width: 0.05
  friction_compensation: false
trajectory:
  type: infinity
  amplitude: 1.5
  period: 30
  center: [0, 0]
  start_time: 0
simulation:
  duration: 30
  control_period: 0.001
  substeps: 1
  torque_limit: none
  delay: false
initial:
  x: 0
  y: 0
  phi: 0
  omega: [0, 0]
metrics:
  convergence_tolerance: 0.01
  reaching_tolerance: 0.05
ensemble:
  size: 16
  seed: 1
  corners: false
  m_c: [94, 188]
  I_zzc: [6.609, 13.218]
  I_yy: [0.139, 0.278]
  F_v: [0, 1]
  F_s: [0, 2]
