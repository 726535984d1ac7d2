# The field profile for a robot whose pose comes from its wheel odometry
# (no external localisation): the controller reads x, y and phi
# dead-reckoned from its encoders, so a wheel that slips moves the robot
# where the controller cannot see it. Nothing in the loop can correct that;
# the tuner can only keep the commanded traction within what the tyres can
# carry. docs/contact.md ("Tuning for odometry") gives the figures:
#   asmc tune --scenario paper-infinity --config scenarios/tune/odometry.yaml --controller auto --out gains.json
#   asmc validate --gains gains.json --ensemble 200 --seed 1001 --engine mujoco --long-horizon 0
# Everything else is scenarios/tune/field.yaml.

scenario:
  simulation:
    pose: odometry         # dead reckoning from the encoder counts, with the nominal r and b
    noise:
      position: 0          # no localisation: the pose is the odometry's
      heading: 0
    encoder:
      ticks: 4096
      bandwidth: 40
    delay: 1
    actuator:
      lag: 0.004
      rate_limit: 5000
    torque_limit: 100
  ensemble:
    control_period: [0.001, 0.005]
    m_c: [75.2, 225.6]
    I_zzc: [5.2872, 15.862]
    I_yy: [0.1112, 0.3336]
    F_v: [0, 1]
    F_s: [0, 2]
    events:
      load_time: [8, 22]
      load_fraction: [-0.2, 0.5]
      terrain_time: [5, 25]
      terrain_coulomb: [0, 3]
      terrain_viscous: [0, 0.3]

criteria:
  tail_max: 0.01
  torque_rms: 30
  chattering: 10000
  gain_at_max: 0.05

long_horizon:
  duration: 300
  members: 8

objective:
  aggregate: mean
  weights:
    tail_rms: 3000

constraints:
  no_failures: true
  failure_margin: 0.85
  gain_drift_max: 0.01
  windup_rate_max: 0.0033
  layer_slope_max: 0.5
  # The traction each wheel commands, |tau_i| / r, against what its tyre
  # carries, mu_i N_i (N_i its static share of the weight, mu_i 1): on every
  # member and at every step, with 20 % kept for the load moving under
  # acceleration and for a tyre below its nominal friction.
  traction_peak_max: 0.8

variables:
  width: [0.005, 2.0]

search:
  budget: 1500

ensemble:
  size: 32
