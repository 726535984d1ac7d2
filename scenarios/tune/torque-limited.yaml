# Tuning under a hard limit on the peak wheel torque of every member, and
# a CVaR objective (mean of the worst 20 % of members) instead of the mean.
objective:
  aggregate: cvar:0.8
constraints:
  torque_peak_max: 200      # N m, worst member
search:
  algorithm: default        # GN_CRS2_LM then LN_BOBYQA; the limit enters as a penalty
# The range of k_max these sets were searched in (results/tuning/ideal/).
variables:
  k_max: [2, 60]
# As these sets were searched: ASMC alone, not also from the optimum of the
# fixed-gain SMC it contains (the default since; --nested turns it on here).
nested: false
