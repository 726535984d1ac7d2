#pragma once
/// The reproduce job: the paper's experiment (docs/equations.md sections 5
/// and 7) on both built-in scenarios with the paper's gains, once with the
/// paper's sign switching and once with sat switching, so the chattering of
/// the sign law in discrete time is measured beside its smooth counterpart.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "core/scenario.h"

namespace asmc::app {

struct ReproduceOptions {
  double sat_width = 0.05;  ///< boundary-layer width of the sat runs [m/s]
  long long threads = 0;
  std::vector<OptionRow> Rows() {
    return {{"--sat-width", "boundary-layer width of the sat runs [m/s]", &sat_width, Number(0.0, 1e3, true)},
            ThreadsRow(&threads)};
  }
  Problem Validate() const {
    ReproduceOptions copy = *this;
    return ValidateRows(copy.Rows());
  }
};

struct ReproduceSummary {
  struct Case {
    std::string scenario;  ///< paper-infinity or paper-circle
    Switching switching;
    std::string folder;  ///< "infinity-sign", ...
    Scenario sc;
    std::vector<LogRow> log;
    RunMetrics metrics;
    nlohmann::json Document() const;  ///< its metrics.json
  };
  std::vector<Case> cases;  ///< each scenario with sign, then with sat
  double sat_width = 0.05;
  nlohmann::json Document() const;  ///< every case's document (metrics.json)
  /// summary.md: the metrics of each run, then each against the paper's claims.
  std::string Markdown() const;
};

ReproduceSummary ReproduceJob(const ReproduceOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
