// This consumer's own core/scenario.h: an installed asmc header that
// included "core/scenario.h" instead of "asmc/core/scenario.h" would reach
// this one and stop the build.
#error "asmc's installed headers reached the consumer's own core/scenario.h"
