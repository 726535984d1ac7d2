#include "identification/input_design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/format.h"

namespace asmc::ident {
namespace {

/// The largest |torque| of an input, offsets included.
double PeakTorque(const std::vector<LogSample>& log) {
  double peak = 0.0;
  for (const LogSample& s : log) peak = std::max({peak, std::abs(s.tau[0]), std::abs(s.tau[1])});
  return peak;
}

struct Design {
  RecordOptions record;
  double logdet = -std::numeric_limits<double>::infinity();
  std::string text;
};

}  // namespace

/// The equation-error regressor of the base parameters on a noise-free
/// simulated log: tau_i = (Hs (w1' + w2') +- Hd (w1' - w2')) / 2 + F_v,i w_i
/// + F_s,i level_i(w_i); columns scaled by the parameters' values (relative
/// sensitivities), rows by 1 / sigma. Returns log det of J^T J / rows.
double LogDetInformation(const std::vector<LogSample>& log, const WheelModel<double>& m, double dt,
                         Eigen::MatrixXd* info) {
  const double value[kDesignCount] = {m.h11 + m.h12, m.h11 - m.h12, m.fv[0], m.fv[1], m.fs[0], m.fs[1]};
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(kDesignCount, kDesignCount);
  long rows = 0;
  for (std::size_t k = 1; k + 1 < log.size(); ++k) {
    double wd[2], w[2];
    for (int i = 0; i < 2; ++i) {
      wd[i] = (log[k + 1].omega[i] - log[k - 1].omega[i]) / (2.0 * dt);
      w[i] = log[k].omega[i];
    }
    for (int i = 0; i < 2; ++i) {
      Eigen::Matrix<double, kDesignCount, 1> row = Eigen::Matrix<double, kDesignCount, 1>::Zero();
      row(0) = 0.5 * (wd[0] + wd[1]);
      row(1) = (i == 0 ? 0.5 : -0.5) * (wd[0] - wd[1]);
      row(2 + i) = w[i];
      row(4 + i) = std::tanh(w[i] / 0.01);
      for (int p = 0; p < kDesignCount; ++p) row(p) *= std::max(std::abs(value[p]), 1e-3);
      F += row * row.transpose();
      ++rows;
    }
  }
  F /= static_cast<double>(std::max(1L, rows));
  if (info) *info = F;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(F);
  double logdet = 0.0;
  for (int p = 0; p < kDesignCount; ++p) {
    const double d = ldlt.vectorD()(p);
    if (!(d > 0.0)) return -std::numeric_limits<double>::infinity();
    logdet += std::log(d);
  }
  return logdet;
}

std::string DescribeInput(const RecordOptions& r) {
  std::ostringstream os;
  if (r.excitation == ExcitationType::kPrbs)
    os << "prbs, sign held " << FormatNumber(1.0 / (2.0 * r.f_max), 3) << " s, bits " << r.seed;
  else
    os << NameOf(kExcitationTypeNames, r.excitation) << " " << FormatNumber(r.f_min) << "-" << FormatNumber(r.f_max)
       << " Hz";
  if (r.excitation == ExcitationType::kMultisine) os << ", " << r.components << " components, phases " << r.seed;
  // (+ 0.0: a mean of -0 prints as 0)
  os << ", amplitude " << FormatNumber(r.amplitude, 4) << " N m, mean torques [" << FormatNumber(r.offset[0] + 0.0, 3)
     << ", " << FormatNumber(r.offset[1] + 0.0, 3) << "] N m";
  return os.str();
}


InputDesign DesignInput(const WheelModel<double>& plant, const InputDesignOptions& o) {
  const double dt = 1.0 / o.rate;
  // The default recording input, scaled to the limit, is one of the candidates.
  RecordOptions base = o.base;
  base.excitation = ExcitationType::kMultisine;
  base.duration = o.duration;
  base.sample_rate = o.rate;
  base.speed_noise = base.torque_noise = base.speed_quantum = base.encoder_counts = 0.0;
  // Within the input's band: a slow log cannot carry the scenario's top frequency.
  base.f_max = std::min(base.f_max, 0.4 * o.rate);
  base.f_min = std::min(base.f_min, 0.5 * base.f_max);
  // The scenario's own record input first: the reference the design beats.
  std::vector<RecordOptions> candidates = {base};
  candidates.front().offset[0] = candidates.front().offset[1] = 0.0;
  const double nyquist = 0.4 * o.rate;
  for (ExcitationType type : {ExcitationType::kMultisine, ExcitationType::kChirp, ExcitationType::kPrbs})
    for (double f_max : {0.5, 1.0, 2.0, 5.0, 10.0})
      for (double mean : {0.0, 0.25, -0.25})
        for (std::uint64_t seed : {1u, 2u, 3u}) {
          if (f_max > nyquist || (type == ExcitationType::kChirp && seed > 1)) continue;
          // A PRBS holds each sign for at least one sample.
          if (type == ExcitationType::kPrbs && 2.0 * f_max > o.rate) continue;
          RecordOptions r = base;
          r.excitation = type;
          r.f_min = std::min(0.05, f_max / 10.0);
          r.f_max = f_max;
          r.seed = seed;
          r.offset[0] = mean;  // fractions of the limit until scaled
          r.offset[1] = -mean;
          candidates.push_back(r);
        }
  Design best, reference;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    RecordOptions r = candidates[c];
    // Scale: the peak of the unit input plus the mean torque within the limit.
    const double mean = r.offset[0];
    r.offset[0] = r.offset[1] = 0.0;
    r.amplitude = 1.0;
    const double unit_peak = PeakTorque(RecordOpenLoop(plant, r, o.initial));
    if (!(unit_peak > 0.0)) continue;
    // The input at a fraction f of the torque limit, and its peak speed.
    auto at = [&](double f) {
      RecordOptions scaled = r;
      scaled.amplitude = f * (1.0 - std::abs(mean)) * o.torque_limit / unit_peak;
      scaled.offset[0] = f * mean * o.torque_limit;
      scaled.offset[1] = -f * mean * o.torque_limit;
      return scaled;
    };
    auto peak_speed = [&](const std::vector<LogSample>& log) {
      double speed = 0.0;
      for (const LogSample& s : log) speed = std::max({speed, std::abs(s.omega[0]), std::abs(s.omega[1])});
      return speed;
    };
    r = at(1.0);
    std::vector<LogSample> log = RecordOpenLoop(plant, r, o.initial);
    if (PeakTorque(log) > o.torque_limit * (1.0 + 1e-9)) continue;
    if (o.speed_limit > 0.0 && peak_speed(log) > o.speed_limit) {
      // Over the speed limit at full torque: the largest fraction within it
      // (bisection; the speed grows with the input's scale).
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 20; ++it) {
        const double mid = 0.5 * (lo + hi);
        (peak_speed(RecordOpenLoop(plant, at(mid), o.initial)) <= o.speed_limit ? lo : hi) = mid;
      }
      if (!(lo > 0.0)) continue;
      r = at(lo);
      log = RecordOpenLoop(plant, r, o.initial);
    }
    const double logdet = LogDetInformation(log, plant, dt, nullptr);
    if (c == 0) reference = {r, logdet, DescribeInput(r)};
    if (c == 0 && !std::isfinite(logdet)) reference.logdet = -std::numeric_limits<double>::infinity();
    if (logdet > best.logdet) best = {r, logdet, DescribeInput(r)};
  }
  if (!std::isfinite(best.logdet))
    throw std::invalid_argument("excite: no candidate input excites every parameter within the torque limit of " +
                                FormatNumber(o.torque_limit) + " N m" +
                                (o.speed_limit > 0.0 ? " and the speed limit of " + FormatNumber(o.speed_limit) + " rad/s"
                                                     : ""));
  InputDesign out;
  out.record = best.record;
  out.logdet = best.logdet;
  out.text = best.text;
  out.reference_logdet = reference.logdet;
  out.candidates = candidates.size();
  out.log = RecordOpenLoop(plant, best.record, o.initial);
  LogDetInformation(out.log, plant, dt, &out.information);
  return out;
}

}  // namespace asmc::ident
