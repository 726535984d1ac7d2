#include "identification/prediction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "identification/wheel_step.h"
#include "core/format.h"

namespace asmc::ident {
namespace {

double Sum(const std::array<double, 2>& v, int wheel) { return wheel < 0 ? v[0] + v[1] : v[wheel]; }

double Fit(double sse, double sst) { return sst > 0.0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0; }

}  // namespace

double PredictionScore::FitPercent(int wheel) const {
  if (diverged) return -std::numeric_limits<double>::infinity();
  return Fit(Sum(sse, wheel), Sum(sst, wheel));
}

double PredictionScore::PersistenceFitPercent(int wheel) const {
  return Fit(Sum(persistence_sse, wheel), Sum(sst, wheel));
}

double PredictionScore::RmsError(int wheel) const {
  if (diverged) return std::numeric_limits<double>::infinity();
  const double n = static_cast<double>(count) * (wheel < 0 ? 2.0 : 1.0);
  return n > 0.0 ? std::sqrt(Sum(sse, wheel) / n) : 0.0;
}

void PredictionScore::Add(const PredictionScore& o) {
  if (count == 0) seconds = o.seconds;
  count += o.count;
  diverged = diverged || o.diverged;
  for (int i = 0; i < 2; ++i) {
    sse[i] += o.sse[i];
    persistence_sse[i] += o.persistence_sse[i];
    sst[i] += o.sst[i];
  }
}

std::vector<PredictionScore> PredictAhead(const WheelLog& log, const std::array<double, kParamCount>& theta,
                                          Parametrisation mode, double r, double b, double coulomb_width,
                                          int substeps, const std::vector<int>& horizons, int stride) {
  const auto step = static_cast<std::size_t>(std::max(1, stride));
  const WheelModel<double> m = ModelFromTheta(theta.data(), mode, r, b, coulomb_width);
  const std::size_t n = log.size();
  const int longest = horizons.empty() ? 0 : *std::max_element(horizons.begin(), horizons.end());
  std::vector<PredictionScore> out(horizons.size());
  double scale = 1.0;
  for (int i = 0; i < 2; ++i)
    for (double v : log.omega[i]) scale = std::max(scale, std::abs(v));
  // Each horizon's targets are the samples k >= horizon; SST about their mean.
  for (std::size_t j = 0; j < horizons.size(); ++j) {
    PredictionScore& s = out[j];
    s.horizon = horizons[j];
    s.seconds = horizons[j] * log.dt;
    const auto k = static_cast<std::size_t>(horizons[j]);
    if (k < 1 || k >= n) continue;
    // Targets t = start + k for the starts 0, step, 2 step, ... below n - k.
    long count = 0;
    for (std::size_t t = k; t < n; t += step) ++count;
    s.count = count;
    for (int i = 0; i < 2; ++i) {
      double mean = 0.0;
      for (std::size_t t = k; t < n; t += step) mean += log.omega[i][t];
      mean /= static_cast<double>(count);
      for (std::size_t t = k; t < n; t += step) {
        s.sst[i] += std::pow(log.omega[i][t] - mean, 2);
        s.persistence_sse[i] += std::pow(log.omega[i][t] - log.omega[i][t - k], 2);
      }
    }
  }
  const double h = log.dt / std::max(1, substeps);
  std::vector<std::array<double, 2>> ahead(static_cast<std::size_t>(longest) + 1);
  for (std::size_t start = 0; start + 1 < n; start += step) {
    // One run from each start serves every horizon.
    double w[2] = {log.omega[0][start], log.omega[1][start]};
    const std::size_t steps = std::min<std::size_t>(static_cast<std::size_t>(longest), n - 1 - start);
    bool blew_up = false;
    for (std::size_t k = 1; k <= steps; ++k) {
      if (blew_up) {  // a run that blew up stays there: no more steps of it to integrate
        ahead[k] = ahead[k - 1];
        continue;
      }
      const double tau[2] = {log.tau[0][start + k - 1], log.tau[1][start + k - 1]};
      for (int s = 0; s < std::max(1, substeps); ++s) WheelRk4(m, w, tau, h);
      if (!std::isfinite(w[0]) || !std::isfinite(w[1]) ||
          std::max(std::abs(w[0]), std::abs(w[1])) > 1e3 * scale)
        blew_up = true;
      ahead[k] = {w[0], w[1]};
    }
    for (std::size_t j = 0; j < horizons.size(); ++j) {
      const auto k = static_cast<std::size_t>(horizons[j]);
      if (k < 1 || k > steps) continue;
      PredictionScore& s = out[j];
      if (blew_up) s.diverged = true;
      for (int i = 0; i < 2; ++i) s.sse[i] += std::pow(log.omega[i][start + k] - ahead[k][i], 2);
    }
  }
  return out;
}

std::vector<int> ParseHorizons(const std::string& text, double dt) {
  std::vector<int> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    pos = comma + 1;
    const bool seconds = !item.empty() && item.back() == 's';
    const std::string number = seconds ? item.substr(0, item.size() - 1) : item;
    double v = 0.0;
    if (!ParseFiniteNumber(number, &v) || !(v > 0.0) ||
        (!seconds && v != std::floor(v)) || v > 1e6)
      throw std::invalid_argument("'" + item +
                                  "' is not a horizon: give whole samples (1,3,10) or seconds (0.5s,1.5s), each > 0");
    const int k = seconds ? std::max(1, static_cast<int>(std::lround(v / dt))) : static_cast<int>(v);
    if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace asmc::ident
