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
/// With the MuJoCo engine or the pose from odometry, the log's columns and
/// per step the true tracking error, each wheel's slip ratio and the
/// odometry's error (kContactLogHeader); just the log when `contact` is
/// empty.
std::string LogToCsv(const std::vector<LogRow>& log, const std::vector<ContactRow>& contact);
inline constexpr const char* kContactLogHeader = ",et1,et2,slip1,slip2,drift";
void WriteLogCsv(const std::string& path, const std::vector<LogRow>& log,
                 const std::vector<ContactRow>& contact = {});

nlohmann::json MetricsToJson(const RunMetrics& m);
/// A few lines a control engineer reads first.
std::string FormatMetrics(const RunMetrics& m);

/// Writes a recorded wheel log (kRecordedLogHeader columns) atomically.
void WriteRecordedLog(const std::string& path, const std::vector<LogSample>& log);

/// Writes JSON (pretty, 2 spaces) atomically.
void WriteJson(const std::string& path, const nlohmann::json& j);

}  // namespace asmc::app
