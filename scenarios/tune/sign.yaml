# Tune the paper's own law: sign switching, every other default kept.
# Shows how much the gains alone change, with the switching function fixed.
switching: sign

# The range of k_max these sets were searched in (results/tuning/ideal/).
variables:
  k_max: [2, 60]
# As these sets were searched: ASMC alone, not also from the optimum of the
# fixed-gain SMC it contains (the default since; --nested turns it on here).
nested: false
