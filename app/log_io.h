#pragma once
/// Reading wheel-log files (docs/equations.md section 6) and the flags that say how
/// to adapt them; the adaptation itself is identification's
/// (identification/log_adapt.h).

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "core/log_recorder.h"
#include "identification/log_adapt.h"

namespace asmc::app {

/// How a log file is read: identification's adaptation (column map, units,
/// current to torque, resampling).
using LogReadOptions = ident::LogAdaptation;
using ident::kLogColumns;

/// Parses "tau1=curR,omega1=velR"; throws InputError naming the flag.
std::map<std::string, std::string> ParseColumnMap(const std::string& text, const std::string& source);
/// Parses "KT:GEAR:ETA:BIAS"; throws InputError naming the flag.
ident::CurrentToTorque ParseCurrentToTorque(const std::string& text, const std::string& source);

/// Reads and adapts one file; `notes` receives what was done to it. Throws
/// InputError naming the file (and line) for every problem.
/// The most rows a log given to identify may have, and the most samples
/// its training logs may hold together: a fit of 500 000 samples takes
/// about 30 s and 0.7 GB on a 2-core machine (docs/identification.md).
inline constexpr std::size_t kMaxLogRows = 500000;

ident::WheelLog ReadWheelLog(const std::string& path, const LogReadOptions& options,
                             std::vector<std::string>* notes);

}  // namespace asmc::app
