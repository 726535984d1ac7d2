#pragma once
/// asmc pil (docs/deploy.md, "On the target processor"): the exported
/// controller of a gain set built with arm-none-eabi-gcc for a Cortex-M4F
/// (-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard) and run on QEMU's
/// MPS2-AN386 board, replaying the simulator's run through it (semihosting
/// for the files): the largest torque difference from the simulator, the
/// code size, and the instructions per step (QEMU's -icount, where the
/// SysTick counts instructions, calibrated on a loop of known length).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"

namespace asmc::app {

struct PilOptions {
  ScenarioRequest request;     ///< --gains (required): the gain set to run on the target
  std::string real = "float";  ///< the controller's arithmetic on the target
  double replay_duration = 30.0;
  std::optional<double> tolerance;  ///< [N m]; default 1e-9 (double), 0.5 (float)
  double timeout = 600.0;           ///< seconds QEMU may run
  std::vector<OptionRow> Rows() {
    std::vector<OptionRow> rows = ScenarioRows(request, true);
    rows.push_back({"--real", "the controller's arithmetic on the target: float (the FPU) or double (in software)",
                    &real, Choice({"float", "double"})});
    rows.push_back({"--replay-duration", "seconds of the simulator's run replayed on the target", &replay_duration,
                    Number(0.0, 3600.0, true)});
    rows.push_back({"--tolerance",
                    "largest torque difference from the simulator that passes [N m] (default: 1e-9 for double, 0.5 "
                    "for float)",
                    &tolerance, Number(0.0, 1e6)});
    rows.push_back({"--timeout", "seconds the emulated run may take", &timeout, Number(1.0, 86400.0)});
    return rows;
  }
  Problem Validate() const {
    PilOptions copy = *this;
    return ValidateRows(copy.Rows());
  }
  double Tolerance() const { return tolerance ? *tolerance : (real == "double" ? 1e-9 : 0.5); }
};

struct PilSummary {
  nlohmann::json document;  ///< the report (format asmc-pil/1)
  bool passed = false;      ///< every replay within the tolerance
  nlohmann::json Document() const { return document; }
  std::string Markdown() const;
  std::string Text() const;
  /// 0 when every replay is within the tolerance, 1 when not (as asmc_replay).
  int ExitStatus() const { return passed ? 0 : 1; }
};

/// Exports the gain set into a scratch folder, builds it for the target,
/// runs it on QEMU and reports; the scratch folder goes with it. A missing
/// cross compiler or QEMU is an InputError naming the Debian package.
PilSummary PilJob(const PilOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
