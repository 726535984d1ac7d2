#pragma once
/// k-step-ahead prediction, as system identification scores a model
/// (MATLAB's `compare` with a prediction horizon): from every sample i the
/// model starts at the measured speeds, runs k samples on the measured
/// torques, and its speeds at i + k are compared with the measurements.
/// Beside it, persistence: the speeds at i held for k samples. A model that
/// does not beat persistence adds nothing a controller could use.

#include <array>
#include <string>
#include <vector>

#include "identification/identify.h"

namespace asmc::ident {

/// Sums of one horizon over one or more logs, so that scores pool exactly.
struct PredictionScore {
  int horizon = 0;   ///< samples ahead
  double seconds = 0.0;  ///< horizon * dt (of the first log pooled)
  long count = 0;    ///< predictions scored per wheel
  std::array<double, 2> sse{}, persistence_sse{}, sst{};  ///< per wheel; sst about each log's mean
  bool diverged = false;  ///< a prediction blew up: the model's scores are -inf

  /// 100 (1 - sqrt(SSE / SST)) of one wheel, or of both pooled (wheel = -1).
  double FitPercent(int wheel = -1) const;
  double PersistenceFitPercent(int wheel = -1) const;
  /// RMS error of the model [rad/s], one wheel or both.
  double RmsError(int wheel = -1) const;
  /// Adds another log's sums of the same horizon.
  void Add(const PredictionScore& other);
};

/// Scores of each horizon (in samples, each >= 1) on one log, started from
/// every `stride`-th sample (1: every sample). Horizons longer than the log
/// score nothing (count 0).
std::vector<PredictionScore> PredictAhead(const WheelLog& log, const std::array<double, kParamCount>& theta,
                                          Parametrisation mode, double r, double b, double coulomb_width,
                                          int substeps, const std::vector<int>& horizons, int stride = 1);

/// Horizons from text: "1,3,10" (samples) or "0.5s,1.5s" (seconds, rounded
/// to samples of dt, at least one). Throws std::invalid_argument with what
/// is allowed.
std::vector<int> ParseHorizons(const std::string& text, double dt);

}  // namespace asmc::ident
