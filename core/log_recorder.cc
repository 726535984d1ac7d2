#include "core/log_recorder.h"

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/ensemble.h"

namespace asmc {

const char* ToString(ExcitationType t) { return NameOf(kExcitationTypeNames, t); }

bool ParseExcitationType(const std::string& text, ExcitationType* out) {
  return ParseNamed(kExcitationTypeNames, text, out);
}

Problem RecordOptions::Validate() const {
  std::ostringstream os;
  std::string key;
  if (!(std::isfinite(amplitude) && amplitude >= 0.0))
    key = "amplitude", os << "must be a finite number >= 0 (got " << amplitude << ")";
  else if (!(std::isfinite(f_min) && f_min > 0.0))
    key = "f_min", os << "must be a finite number > 0 (got " << f_min << ")";
  else if (!(std::isfinite(f_max) && f_max >= f_min))
    key = "f_max", os << "must be a finite number >= f_min (got " << f_max << ")";
  else if (components < 1 || components > 1000)
    key = "components", os << "must be a whole number in [1, 1000] (got " << components << ")";
  else if (!(std::isfinite(sample_rate) && sample_rate > 0.0))
    key = "sample_rate", os << "must be a finite number > 0 (got " << sample_rate << ")";
  else if (f_max >= 0.5 * sample_rate)
    key = "f_max", os << "must be below half the sample rate " << 0.5 * sample_rate << " Hz (got " << f_max << ")";
  else if (!(std::isfinite(duration) && duration > 0.0))
    key = "duration", os << "must be a finite number > 0 (got " << duration << ")";
  else if (duration * sample_rate > 5e7)
    key = "duration", os << "more than 5e7 samples (got " << duration << " s)";
  else if (substeps < 1 || substeps > 10000)
    key = "substeps", os << "must be a whole number in [1, 10000] (got " << substeps << ")";
  else if (!(std::isfinite(encoder_counts) && encoder_counts >= 0.0))
    key = "encoder_counts", os << "must be a finite number >= 0 (got " << encoder_counts << ")";
  else if (!(std::isfinite(speed_noise) && speed_noise >= 0.0))
    key = "speed_noise", os << "must be a finite number >= 0 (got " << speed_noise << ")";
  else if (!(std::isfinite(speed_quantum) && speed_quantum >= 0.0))
    key = "speed_quantum", os << "must be a finite number >= 0 (got " << speed_quantum << ")";
  else if (!(std::isfinite(torque_noise) && torque_noise >= 0.0))
    key = "torque_noise", os << "must be a finite number >= 0 (got " << torque_noise << ")";
  else if (!std::isfinite(offset[0]) || !std::isfinite(offset[1]))
    key = "offset", os << "must be two finite numbers";
  return {key, os.str()};
}

double ExcitationTorque(const RecordOptions& o, int wheel, double t) {
  const double two_pi = 2.0 * std::numbers::pi;
  double u = 0.0;
  if (o.excitation == ExcitationType::kMultisine) {
    // Log-spaced frequencies, random phases per wheel (seeded), so the two
    // wheels are excited independently.
    std::uint64_t state = MixSeed(o.seed, 100 + static_cast<std::uint64_t>(wheel));
    const int k_count = o.components;
    double sum = 0.0;
    for (int k = 0; k < k_count; ++k) {
      const double f = k_count == 1
                           ? o.f_min
                           : o.f_min * std::pow(o.f_max / o.f_min, static_cast<double>(k) / (k_count - 1));
      const double phase = two_pi * UniformUnit(state);
      sum += std::sin(two_pi * f * t + phase);
    }
    u = o.amplitude * sum / std::sqrt(static_cast<double>(k_count));
  } else if (o.excitation == ExcitationType::kChirp) {
    // Linear sweep up on wheel 1 and down on wheel 2.
    const double T = o.duration;
    const double f0 = wheel == 0 ? o.f_min : o.f_max;
    const double f1 = wheel == 0 ? o.f_max : o.f_min;
    u = o.amplitude * std::sin(two_pi * (f0 * t + 0.5 * (f1 - f0) * t * t / T));
  } else if (o.excitation == ExcitationType::kPrbs) {
    // A random binary sequence: each interval of 1 / (2 f_max) takes the
    // sign of one seeded bit, the wheels independent.
    const auto interval = static_cast<std::uint64_t>(std::max(0.0, std::floor(2.0 * o.f_max * t)));
    const std::uint64_t bit = MixSeed(MixSeed(o.seed, 200 + static_cast<std::uint64_t>(wheel)), interval) >> 63;
    u = bit ? o.amplitude : -o.amplitude;
  }
  return o.offset[wheel] + u;
}

void ApplySensorModel(const RecordOptions& o, std::vector<LogSample>& log) {
  std::mt19937_64 rng(MixSeed(o.seed, 7));
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double count = o.encoder_counts > 0.0 ? 2.0 * std::numbers::pi / o.encoder_counts : 0.0;
  for (LogSample& s : log) {
    for (int i = 0; i < 2; ++i) {
      if (count > 0.0) s.theta[i] = count * std::round(s.theta[i] / count);
      if (o.speed_noise > 0.0) s.omega[i] += o.speed_noise * gauss(rng);
      if (o.speed_quantum > 0.0) s.omega[i] = o.speed_quantum * std::round(s.omega[i] / o.speed_quantum);
      if (o.torque_noise > 0.0) s.tau[i] += o.torque_noise * gauss(rng);
    }
  }
}

std::vector<LogSample> RecordOpenLoop(const WheelModel<double>& plant, const RecordOptions& o,
                                      const InitialState& initial) {
  if (std::string m = o.Validate(); !m.empty()) throw std::invalid_argument("record." + m);
  if (o.excitation == ExcitationType::kClosedLoop)
    throw std::invalid_argument("record.excitation: closed-loop logs come from RecordClosedLoop");
  const double dt = 1.0 / o.sample_rate;
  const long n = std::lround(o.duration * o.sample_rate);
  std::vector<LogSample> log;
  log.reserve(static_cast<std::size_t>(n));
  double x[kStateSize] = {initial.x, initial.y, initial.phi, 0.0, 0.0, initial.omega[0], initial.omega[1]};
  const double h = dt / o.substeps;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const double tau[2] = {ExcitationTorque(o, 0, t), ExcitationTorque(o, 1, t)};
    log.push_back(
        {t, {x[kTheta1], x[kTheta2]}, {x[kOmega1], x[kOmega2]}, {tau[0], tau[1]}, x[kX], x[kY], x[kPhi]});
    for (int s = 0; s < o.substeps; ++s) Rk4Step(plant, x, tau, h);
    for (double v : x)
      if (!std::isfinite(v))
        throw std::invalid_argument("record: the open-loop plant diverged (lower the amplitude)");
  }
  ApplySensorModel(o, log);
  return log;
}

std::vector<LogSample> RecordClosedLoop(const WheelModel<double>& plant, const Controller& controller,
                                        const Trajectory& trajectory, SimOptions simulation,
                                        const MetricsOptions& metrics, const RecordOptions& o,
                                        const InitialState& initial, const WheelModel<double>* after) {
  if (std::string m = o.Validate(); !m.empty()) throw std::invalid_argument("record." + m);
  simulation.control_period = 1.0 / o.sample_rate;
  simulation.duration = o.duration;
  simulation.substeps = o.substeps;
  simulation.encoder = EncoderOptions{};
  std::vector<LogRow> rows;
  const RunResult r = Simulate(plant, controller, trajectory, simulation, metrics, initial, &rows, after);
  if (r.metrics.diverged)
    throw std::invalid_argument("record: the closed loop diverged: " + r.metrics.divergence_reason);
  std::vector<LogSample> log;
  log.reserve(rows.size());
  for (const LogRow& row : rows)
    log.push_back({row[0], {row[4], row[5]}, {row[6], row[7]}, {row[8], row[9]}, row[1], row[2], row[3]});
  ApplySensorModel(o, log);
  return log;
}

}  // namespace asmc
