/* The exported controller's step behind a call, compiled as a user would
 * compile the header (C99, -O2, no -march=native): once with double and
 * once with -DASMC_REAL=float (ASMC_BENCH_SUFFIX names the pair). */
#include <stddef.h>

#include "asmc_controller.h"

#define ASMC_CAT2(a, b) a##b
#define ASMC_CAT(a, b) ASMC_CAT2(a, b)

size_t ASMC_CAT(asmc_bench_size_, ASMC_BENCH_SUFFIX)(void) { return sizeof(asmc_controller); }

void ASMC_CAT(asmc_bench_init_, ASMC_BENCH_SUFFIX)(void *c) { asmc_controller_init((asmc_controller *)c); }

void ASMC_CAT(asmc_bench_step_, ASMC_BENCH_SUFFIX)(void *c, double ts, const double meas[5], const double ref[6],
                                                  double tau[2]) {
  asmc_controller_step((asmc_controller *)c, ts, meas, ref, tau);
}
