#pragma once
/// Writing what a run produced: the log CSV, metrics JSON, a text summary.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/log_recorder.h"
#include "core/metrics.h"
#include "core/simulator.h"

namespace asmc::app {

/// The log as CSV with the kLogHeader columns.
std::string LogToCsv(const std::vector<LogRow>& log);
void WriteLogCsv(const std::string& path, const std::vector<LogRow>& log);

nlohmann::json MetricsToJson(const RunMetrics& m);
/// A few lines a control engineer reads first.
std::string FormatMetrics(const RunMetrics& m);

/// Writes a recorded wheel log (kRecordedLogHeader columns) atomically.
void WriteRecordedLog(const std::string& path, const std::vector<LogSample>& log);

/// Writes JSON (pretty, 2 spaces) atomically.
void WriteJson(const std::string& path, const nlohmann::json& j);

}  // namespace asmc::app
