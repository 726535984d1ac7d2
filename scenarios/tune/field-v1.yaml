# The field profile, first edition (kept for comparison; scenarios/tune/field.yaml
# is the current one): what a real differential-drive platform adds to the
# simulation, so that a tuned gain set holds on the robot and not only in
# an ideal loop. docs/tuning.md ("The field profile") gives the reason for
# every number. Use it with any scenario:
#   asmc tune --scenario paper-infinity --config scenarios/tune/field-v1.yaml --out gains.json
# The gain file records all of it; asmc validate, simulate --gains and
# stress then run under the same conditions.

# As the first edition's sets were searched: the law alone, not also from
# the optimum of the law it contains (the default since; --nested turns it on).
nested: false

scenario:
  simulation:
    noise:
      position: 0.002      # m, on x and y
      heading: 0.003       # rad, on phi
      wheel_speed: 0.02    # rad/s, on omega1 and omega2
    delay: true            # the torque computed at t is applied at t + Ts
    torque_limit: 100      # N m per wheel
  ensemble:
    control_period: [0.001, 0.005]   # s, drawn per member
    # The box reaches 20 % below the controller's nominal model (m_c 94,
    # I_zzc 6.609, I_yy 0.139), so lighter plants than the model are in it.
    m_c: [75.2, 188]
    I_zzc: [5.2872, 13.218]
    I_yy: [0.1112, 0.278]
    F_v: [0, 1]
    F_s: [0, 2]

# A member fails when it diverges or exceeds any of these.
criteria:
  tail_max: 0.01       # m, the paper's tracking tolerance
  torque_rms: 30       # N m, 30 % of the limit: a thermal budget
  chattering: 10000    # N m/s of torque total variation
  gain_at_max: 0.05    # share of the run with k pinned at K_max

# Windup shows only once the gains have had time to move.
long_horizon:
  duration: 300        # s, ten periods of the paper's references
  members: 8           # tuning members checked after the search

objective:
  aggregate: mean
  weights:
    tail_rms: 3000     # 1 per 0.33 mm: the noise floor lifts the tail error to about 1.5 mm

constraints:
  no_failures: true    # no tuning member fails ...
  failure_margin: 0.85 # ... with 15 % to spare, for plants it never saw
  gain_drift_max: 0.01 # m/s^2 per s over the last third: the gains have settled ...
  windup_rate_max: 0.0033 # 1/s: ... and a rising one takes more than 300 s to reach K_max
  layer_slope_max: 0.5 # k Ts rho / w, half of the limit 1 that the delay sets

variables:
  width: [0.005, 2.0]  # m/s: under noise the best boundary layer is wide

search:
  budget: 1500

ensemble:
  size: 32   # with drawn control periods, members share lanes: 32 cost about 1.4 times 16
