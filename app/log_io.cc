#include "app/log_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "core/format.h"

namespace asmc::app {
namespace {

bool IsLogColumn(const std::string& c) {
  return std::find(std::begin(ident::kLogColumns), std::end(ident::kLogColumns), c) != std::end(ident::kLogColumns);
}

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, sep);) out.push_back(part);
  return out;
}

}  // namespace

std::map<std::string, std::string> ParseColumnMap(const std::string& text, const std::string& source) {
  std::map<std::string, std::string> map;
  for (const std::string& item : Split(text, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw MakeInputError(source, "'" + item + "' is not LOGCOLUMN=FILECOLUMN (e.g. tau1=curR)");
    const std::string key = item.substr(0, eq);
    if (!IsLogColumn(key))
      throw MakeInputError(
          source, "'" + key + "' is not a log column (t, theta1, theta2, omega1, omega2, tau1, tau2)");
    map[key] = item.substr(eq + 1);
  }
  return map;
}

ident::CurrentToTorque ParseCurrentToTorque(const std::string& text, const std::string& source) {
  const std::vector<std::string> parts = Split(text, ':');
  ident::CurrentToTorque c;
  if (parts.size() != 4)
    throw MakeInputError(source,
                         "expected KT:GEAR:ETA:BIAS (torque constant [N m/A], gear ratio, efficiency, bias "
                         "current [A]), got '" +
                             text + "'");
  double v[4];
  for (int i = 0; i < 4; ++i) {
    if (!ParseFiniteNumber(parts[static_cast<std::size_t>(i)], &v[i]))
      throw MakeInputError(
          source, "'" + parts[static_cast<std::size_t>(i)] + "' is not a number in KT:GEAR:ETA:BIAS");
  }
  if (!(v[0] > 0 && v[1] > 0 && v[2] > 0 && v[2] <= 1.0 && v[3] >= 0))
    throw MakeInputError(source, "needs KT > 0, GEAR > 0, 0 < ETA <= 1, BIAS >= 0");
  c.enabled = true;
  c.kt = v[0];
  c.gear = v[1];
  c.eta = v[2];
  c.bias = v[3];
  return c;
}

ident::WheelLog ReadWheelLog(const std::string& path, const ident::LogAdaptation& options,
                             std::vector<std::string>* notes) {
  // Bounded before it is parsed: a row costs about 100 bytes held as
  // numbers, and the fit's time grows with the samples.
  const std::string text = ReadTextFile(path, "log");
  const auto rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  if (rows > kMaxLogRows)
    throw MakeInputError(path, "a log of " + std::to_string(rows) + " rows, above the " + std::to_string(kMaxLogRows) +
                                   " a log may have (8 minutes at 1 kHz); cut it into shorter logs, or keep "
                                   "every n-th row");
  const CsvTable csv = ParseCsv(text, path);
  ident::LogTable table;
  table.header = csv.header;
  table.rows = csv.rows;
  table.line = csv.line;
  try {
    return ident::AdaptLog(table, path, options, notes);
  } catch (const std::invalid_argument& e) {
    throw MakeInputError(path, e.what());
  }
}

}  // namespace asmc::app
