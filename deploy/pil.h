#pragma once
/// Processor in the loop (docs/deploy.md, "On the target processor"): the
/// exported controller built for a Cortex-M4F and run on QEMU's MPS2-AN386
/// board, replaying the simulator's run through it. These are the texts of
/// the bare-metal program (start-up, linker script, the replay harness) and
/// the reader of what it prints; app/pil.h builds and runs them.

#include <string>

namespace asmc::deploy {

/// The Cortex-M4F's start-up: the vector table, the FPU enabled, .data and
/// .bss set up, semihosting's handles, then main (its status to exit).
extern const char* const kPilStartup;
/// The linker script of the MPS2-AN386 board: code at 0x0, RAM at
/// 0x20000000 (4 MB each).
extern const char* const kPilLinkerScript;
/// The harness: counts 200000 instructions on the SysTick as a
/// calibration, then replays asmc_replay.csv (and asmc_replay_counts.csv
/// where the controller has encoders) through the header, timing each step
/// on the SysTick, and prints one "result:" line a file.
extern const char* const kPilHarness;
/// A translation unit whose only code is the controller (its init and
/// steps out of line), for its size on the target.
extern const char* const kPilSizeProbe;

/// What the harness printed.
struct PilRun {
  double calibration_ticks = 0.0;  ///< SysTick ticks of the 200000-instruction loop
  struct Replay {
    std::string file;
    long steps = 0;
    double worst = 0.0;  ///< largest torque difference [N m]
    double ticks = 0.0;  ///< SysTick ticks inside the steps, summed
  };
  Replay replay, counts;  ///< counts.steps == 0: no counts replay
  /// Instructions of one step, from the ticks and the calibration.
  double InstructionsPerStep(const Replay& r) const {
    return r.steps > 0 && calibration_ticks > 0 ? r.ticks * (200000.0 / calibration_ticks) / r.steps : 0.0;
  }
};
/// Parses the harness's output; throws std::runtime_error naming what is
/// missing when the run did not print it (an error, a crash).
PilRun ParsePilOutput(const std::string& text);

}  // namespace asmc::deploy
