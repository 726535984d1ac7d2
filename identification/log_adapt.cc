#include "identification/log_adapt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace asmc::ident {
namespace {

double Interp(const std::vector<double>& t, const std::vector<double>& y, double at, std::size_t& k) {
  while (k + 2 < t.size() && t[k + 1] < at) ++k;
  const double w = (at - t[k]) / (t[k + 1] - t[k]);
  return y[k] + std::clamp(w, 0.0, 1.0) * (y[k + 1] - y[k]);
}

}  // namespace

int LogTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

std::string LogTable::HeaderList() const {
  std::string out;
  for (const auto& h : header) out += (out.empty() ? "" : ", ") + h;
  return out;
}

WheelLog AdaptLog(const LogTable& table, const std::string& path, const LogAdaptation& o,
                  std::vector<std::string>* notes) {
  auto column = [&](const std::string& name) -> int {
    const auto it = o.columns.find(name);
    if (it != o.columns.end()) {
      const int c = table.Column(it->second);
      if (c < 0)
        throw std::invalid_argument("the column map " + name + "=" + it->second +
                                       " names no column of the file (found: " + table.HeaderList() + ")");
      return c;
    }
    return table.Column(name);
  };
  const int ct = column("t");
  const int cw[2] = {column("omega1"), column("omega2")};
  const int ca[2] = {column("theta1"), column("theta2")};
  const int cu[2] = {column("tau1"), column("tau2")};
  std::vector<std::string> missing;
  if (ct < 0) missing.push_back("t");
  for (int i = 0; i < 2; ++i) {
    if (cw[i] < 0 && ca[i] < 0)
      missing.push_back("omega" + std::to_string(i + 1) + " (or theta" + std::to_string(i + 1) + ")");
    if (cu[i] < 0) missing.push_back("tau" + std::to_string(i + 1));
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw std::invalid_argument("missing columns " + list + " (found: " + table.HeaderList() +
                                   "; map them with --columns, e.g. --columns t=time,tau1=curR)");
  }
  if (table.rows.size() < 2) throw std::invalid_argument("fewer than 2 samples");

  const std::size_t n = table.rows.size();
  std::vector<double> t(n), speed[2], torque[2];
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = table.rows[k][static_cast<std::size_t>(ct)];
    if (k > 0 && !(t[k] > t[k - 1])) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "line %ld: time does not increase (t = %.9g after %.9g)", table.line[k],
                    t[k], t[k - 1]);
      throw std::invalid_argument(msg);
    }
  }
  for (int i = 0; i < 2; ++i) {
    speed[i].resize(n);
    torque[i].resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      speed[i][k] = table.rows[k][static_cast<std::size_t>(cw[i] >= 0 ? cw[i] : ca[i])];
      torque[i][k] = table.rows[k][static_cast<std::size_t>(cu[i])];
    }
  }

  // Uniform sampling: resample when asked or when the stamps are uneven.
  std::vector<double> dts(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) dts[k] = t[k + 1] - t[k];
  std::vector<double> sorted = dts;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double worst = 0.0;
  for (double d : dts) worst = std::max(worst, std::abs(d - median));
  double dt = median;
  if (o.resample > 0.0 || worst > 1e-3 * median) {
    dt = o.resample > 0.0 ? o.resample : median;
    const auto m = static_cast<std::size_t>(std::floor((t.back() - t.front()) / dt + 1e-9)) + 1;
    std::vector<double> tt(m), ss[2], uu[2];
    std::size_t kw[2] = {0, 0}, ku[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      ss[i].resize(m);
      uu[i].resize(m);
    }
    for (std::size_t j = 0; j < m; ++j) {
      tt[j] = t.front() + static_cast<double>(j) * dt;
      for (int i = 0; i < 2; ++i) {
        ss[i][j] = Interp(t, speed[i], tt[j], kw[i]);
        uu[i][j] = Interp(t, torque[i], tt[j], ku[i]);
      }
    }
    if (notes) {
      char msg[200];
      std::snprintf(
          msg, sizeof msg,
          "%s: resampled by linear interpolation to a uniform %.6g s (stamps varied by up to %.3g s)",
          path.c_str(), dt, worst);
      notes->push_back(msg);
    }
    t = std::move(tt);
    for (int i = 0; i < 2; ++i) {
      speed[i] = std::move(ss[i]);
      torque[i] = std::move(uu[i]);
    }
  }

  WheelLog log;
  log.name = path;
  log.dt = dt;
  log.t = t;
  for (int i = 0; i < 2; ++i) {
    std::vector<double> w = speed[i];
    if (cw[i] < 0) {
      w = SmoothDerivative(speed[i], dt, o.differentiator);  // angles -> speeds
      if (notes && i == 0) notes->push_back(path + ": wheel speeds differentiated from the encoder angles");
    }
    if (o.speed_unit == "m/s")
      for (double& v : w) v /= o.wheel_radius;
    std::vector<double> u = torque[i];
    if (o.current.enabled)
      for (double& v : u) v = o.current.kt * o.current.gear * o.current.eta * (v - o.current.bias);
    if (o.unsigned_current) {
      // Sign from the direction of motion; at rest, from the nearest moving sample.
      const double eps = 1e-9;
      std::vector<double> sign(w.size(), 0.0);
      double last = 0.0;
      for (std::size_t k = 0; k < w.size(); ++k) {
        if (std::abs(w[k]) > eps) last = w[k] > 0 ? 1.0 : -1.0;
        sign[k] = last;
      }
      double next = 0.0;
      for (std::size_t k = w.size(); k-- > 0;) {
        if (std::abs(w[k]) > eps) next = w[k] > 0 ? 1.0 : -1.0;
        if (sign[k] == 0.0) sign[k] = next != 0.0 ? next : 1.0;
      }
      for (std::size_t k = 0; k < u.size(); ++k) u[k] *= sign[k];
    }
    log.omega[i] = std::move(w);
    log.tau[i] = std::move(u);
  }
  return log;
}

}  // namespace asmc::ident
