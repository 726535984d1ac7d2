#include "deploy/pil.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace asmc::deploy {

const char* const kPilStartup = R"(/* Cortex-M4F start-up for QEMU's mps2-an386 (asmc pil). */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern int main(void);
extern void initialise_monitor_handles(void);

void Reset_Handler(void);
static void Fault_Handler(void) { exit(3); }

__attribute__((section(".isr_vector"), used)) static const void *const vectors[16] = {
    &_estack, (const void *)Reset_Handler, (const void *)Fault_Handler, (const void *)Fault_Handler,
    (const void *)Fault_Handler, (const void *)Fault_Handler, (const void *)Fault_Handler, 0, 0, 0, 0,
    (const void *)Fault_Handler, (const void *)Fault_Handler, 0, (const void *)Fault_Handler,
    (const void *)Fault_Handler};

void Reset_Handler(void) {
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  uint32_t *s, *d;
  *cpacr |= (0xFu << 20); /* CP10 and CP11, the FPU: full access */
  __asm volatile("dsb\n isb");
  for (s = &_sidata, d = &_sdata; d < &_edata;) *d++ = *s++;
  for (d = &_sbss; d < &_ebss;) *d++ = 0;
  initialise_monitor_handles();
  exit(main());
}
)";

const char* const kPilLinkerScript = R"(/* QEMU mps2-an386: 4 MB of code at 0x0, 4 MB of RAM at 0x20000000 (asmc pil). */
MEMORY { FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
         RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M }
ENTRY(Reset_Handler)
_estack = ORIGIN(RAM) + LENGTH(RAM);
SECTIONS {
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text*) *(.rodata*) KEEP(*(.init)) KEEP(*(.fini)) } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _sidata = LOADADDR(.data);
  .data : { _sdata = .; *(.data*) _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { _sbss = .; __bss_start__ = .; *(.bss*) *(COMMON) _ebss = .; __bss_end__ = .; end = .; } > RAM
}
)";

const char* const kPilHarness = R"(/* asmc pil: replays the simulator's run through asmc_controller.h on the
 * target, timing each step on the SysTick (run under QEMU's -icount, where
 * the clock counts instructions). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "asmc_controller.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static uint32_t since(uint32_t t0) { return (t0 - SYST_CVR) & 0xFFFFFFu; }

static int replay(const char *path, int counts) {
  FILE *in = fopen(path, "r");
  char header[512];
  double row[15], worst = 0.0, ticks = 0.0;
  long rows = 0;
  asmc_controller c;
  if (!in || !fgets(header, sizeof header, in)) {
    printf("error: %s: cannot read\n", path);
    return 2;
  }
  asmc_controller_init(&c);
  for (;;) {
    double tau[2];
    int k, got = 0;
    uint32_t t0;
    for (k = 0; k < 15; ++k) got += fscanf(in, k ? ",%lf" : "%lf", &row[k]);
    if (got != 15) break;
    t0 = SYST_CVR;
#ifdef ASMC_ENC_TICKS
    if (counts) {
      const long n[2] = {(long)row[5], (long)row[6]};
      asmc_controller_step_counts(&c, row[1], &row[2], n, &row[7], tau);
    } else
#endif
      asmc_controller_step(&c, row[1], &row[2], &row[7], tau);
    ticks += (double)since(t0);
    for (k = 0; k < 2; ++k) {
      const double d = fabs(tau[k] - row[13 + k]);
      if (!(d <= worst)) worst = d;
    }
    ++rows;
  }
  fclose(in);
  (void)counts;
  printf("result: %s %ld steps, largest torque difference %.17g N m, %.0f ticks\n", path, rows, worst, ticks);
  return rows > 0 ? 0 : 2;
}

int main(void) {
  int status;
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 5u; /* on, the processor clock, no interrupt */
  {
    const uint32_t t0 = SYST_CVR;
    uint32_t n = 100000u;
    __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n));
    printf("calibration: 200000 instructions, %lu ticks\n", (unsigned long)since(t0));
  }
  status = replay("asmc_replay.csv", 0);
#ifdef ASMC_ENC_TICKS
  if (status == 0) status = replay("asmc_replay_counts.csv", 1);
#endif
  return status;
}
)";

const char* const kPilSizeProbe = R"(/* The controller alone, out of line: its size on the target (asmc pil). */
#include "asmc_controller.h"
void asmc_pil_init(asmc_controller *c) { asmc_controller_init(c); }
void asmc_pil_step(asmc_controller *c, double ts, const double meas[5], const double ref[6], double tau[2]) {
  asmc_controller_step(c, ts, meas, ref, tau);
}
#ifdef ASMC_ENC_TICKS
void asmc_pil_step_counts(asmc_controller *c, double ts, const double pose[3], const long counts[2],
                          const double ref[6], double tau[2]) {
  asmc_controller_step_counts(c, ts, pose, counts, ref, tau);
}
#endif
)";

PilRun ParsePilOutput(const std::string& text) {
  PilRun run;
  bool calibrated = false;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    double ticks = 0.0;
    if (std::sscanf(line.c_str(), "calibration: 200000 instructions, %lf ticks", &ticks) == 1) {
      run.calibration_ticks = ticks;
      calibrated = true;
      continue;
    }
    char file[256];
    PilRun::Replay r;
    if (std::sscanf(line.c_str(), "result: %255s %ld steps, largest torque difference %lf N m, %lf ticks", file,
                    &r.steps, &r.worst, &r.ticks) == 4) {
      r.file = file;
      (r.file == "asmc_replay_counts.csv" ? run.counts : run.replay) = r;
    }
  }
  if (!calibrated || run.calibration_ticks <= 0.0)
    throw std::runtime_error("the target program printed no calibration");
  if (run.replay.steps <= 0) throw std::runtime_error("the target program printed no replay result");
  return run;
}

}  // namespace asmc::deploy
