# The ideal-simulation sets of results/tuning/ideal/ (no sensor noise, no
# delay, no torque limit, a fixed 1 ms period): the defaults, with the range
# of k_max those sets were searched in (the default now reaches 80 m/s^2, so
# that every fixed-gain set lies inside an ASMC space).
variables:
  k_max: [2, 60]
# As these sets were searched: ASMC alone, not also from the optimum of the
# fixed-gain SMC it contains (the default since; --nested turns it on here).
nested: false
