#include "app/run_output.h"

#include <cmath>

#include <cstdio>
#include <sstream>
#include <type_traits>

#include "app/file_io.h"

namespace asmc::app {

std::string LogToCsv(const std::vector<LogRow>& log) {
  std::string out;
  out.reserve(log.size() * 18 * 14 + 128);
  out += kLogHeader;
  out += '\n';
  char buf[32];
  for (const LogRow& row : log) {
    for (std::size_t j = 0; j < row.size(); ++j) {
      const int n = std::snprintf(buf, sizeof buf, j == 0 ? "%.6f" : "%.9g", row[j]);
      out.append(buf, static_cast<std::size_t>(n));
      out += j + 1 < row.size() ? ',' : '\n';
    }
  }
  return out;
}

std::string LogToCsv(const std::vector<LogRow>& log, const std::vector<ContactRow>& contact) {
  if (contact.empty()) return LogToCsv(log);
  std::string out;
  out.reserve(log.size() * 23 * 14 + 160);
  out += kLogHeader;
  out += kContactLogHeader;
  out += '\n';
  char buf[32];
  for (std::size_t k = 0; k < log.size(); ++k) {
    const LogRow& row = log[k];
    for (std::size_t j = 0; j < row.size(); ++j) {
      const int n = std::snprintf(buf, sizeof buf, j == 0 ? "%.6f" : "%.9g", row[j]);
      out.append(buf, static_cast<std::size_t>(n));
      out += ',';
    }
    const ContactRow& c = contact[k];
    const int n = std::snprintf(buf, sizeof buf, "%.9g,%.9g,", c.e_true[0], c.e_true[1]);
    out.append(buf, static_cast<std::size_t>(n));
    const int m = std::snprintf(buf, sizeof buf, "%.6g,%.6g,", c.slip[0], c.slip[1]);
    out.append(buf, static_cast<std::size_t>(m));
    const int d = std::snprintf(buf, sizeof buf, "%.9g\n", c.drift);
    out.append(buf, static_cast<std::size_t>(d));
  }
  return out;
}

void WriteLogCsv(const std::string& path, const std::vector<LogRow>& log, const std::vector<ContactRow>& contact) {
  WriteTextAtomically(path, LogToCsv(log, contact));
}

nlohmann::json MetricsToJson(const RunMetrics& m) {
  // A number that is not finite (`inf` for sign switching's layer slope) is
  // written as its word: JSON has no infinity.
  const auto number = [](double v) {
    if (std::isfinite(v)) return nlohmann::json(v);
    return nlohmann::json(std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
  };
  nlohmann::json j = nlohmann::json::object();
  ForEachMetric(m, [&](const MetricRow& row, const auto& v) {
    using T = std::remove_cvref_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::string>) {
      if (!v.empty()) j[row.name] = v;
    } else if constexpr (std::is_array_v<T>) {
      j[row.name] = row.gain_bounds && !m.has_gain_bounds ? nlohmann::json(nullptr)
                                                         : nlohmann::json::array({number(v[0]), number(v[1])});
    } else if constexpr (std::is_same_v<T, double>) {
      j[row.name] = number(v);
    } else {
      j[row.name] = v;
    }
  });
  return j;
}

std::string FormatMetrics(const RunMetrics& m) {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "  run:               %.3f s, %ld control steps%s\n", m.duration, m.steps,
                m.diverged ? ", DIVERGED" : "");
  os << line;
  if (m.diverged) os << "  divergence:        " << m.divergence_reason << "\n";
  std::snprintf(line, sizeof line, "  tail error:        RMS %.3g m, max %.3g m (last third)\n",
                m.tail_rms, m.tail_max);
  os << line;
  std::snprintf(line, sizeof line, "  ISE / IAE:         %.4g m^2 s / %.4g m s\n", m.ise, m.iae);
  os << line;
  std::snprintf(line, sizeof line, "  convergence time:  %.3f s%s\n", m.convergence,
                m.converged ? "" : " (not converged at the end)");
  os << line;
  std::snprintf(line, sizeof line, "  reaching time:     %.3f s%s\n", m.reaching,
                m.reached ? "" : " (s never entered the layer)");
  os << line;
  std::snprintf(line, sizeof line,
                "  torque:            RMS %.4g N m, peak %.4g N m, effort %.4g N^2 m^2 s\n", m.torque_rms,
                m.torque_peak, m.effort);
  os << line;
  std::snprintf(line, sizeof line, "  chattering:        %.4g N m/s (total variation of tau per second)\n",
                m.chattering);
  os << line;
  std::snprintf(line, sizeof line, "  traction:          peak %.3g of what the tyres carry (|tau_i| / (r mu_i N_i))%s\n",
                m.traction_peak, m.traction_peak > 1.0 ? ": the tyres slip" : "");
  os << line;
  if (m.odometry_drift > 0.0) {
    std::snprintf(line, sizeof line, "  odometry drift:    %.3g m at most (the pose the controller read vs the truth)\n",
                  m.odometry_drift);
    os << line;
  }
  std::snprintf(line, sizeof line, "  gains k1, k2:      [%.4g, %.4g], [%.4g, %.4g]", m.k_lowest[0],
                m.k_highest[0], m.k_lowest[1], m.k_highest[1]);
  os << line;
  if (m.has_gain_bounds) {
    std::snprintf(line, sizeof line, "; at K_min %.0f%% / %.0f%%, at K_max %.0f%% / %.0f%% of steps",
                  100 * m.gain_at_min[0], 100 * m.gain_at_min[1], 100 * m.gain_at_max[0],
                  100 * m.gain_at_max[1]);
    os << line;
  }
  os << "\n";
  return os.str();
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  WriteTextAtomically(path, j.dump(2) + "\n");
}

void WriteRecordedLog(const std::string& path, const std::vector<LogSample>& log) {
  std::string out = std::string(kRecordedLogHeader) + "\n";
  out.reserve(log.size() * 120);
  char buf[512];
  for (const LogSample& s : log) {
    const int n =
        std::snprintf(buf, sizeof buf, "%.10g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", s.t,
                      s.theta[0], s.theta[1], s.omega[0], s.omega[1], s.tau[0], s.tau[1], s.x, s.y, s.phi);
    out.append(buf, static_cast<std::size_t>(n));
  }
  WriteTextAtomically(path, out);
}

}  // namespace asmc::app
