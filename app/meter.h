#pragma once
/// Progress of a long command on stderr (docs/files.md, "Progress"): on a
/// terminal a line redrawn at most ten times a second with the work done,
/// the rate and the time left; nothing of it under -q or when stderr is not
/// a terminal. Lines of their own (a law tuned, a stage done) and the
/// summary at the end print in both cases, not under -q.

#include <chrono>
#include <functional>
#include <string>

namespace asmc::app {

/// Where every meter also reports (label, done, total), at most twenty times
/// a second and at the end, whatever the terminal or -q: the Python
/// module's progress callback. Empty: nowhere.
using ProgressSink = std::function<void(const std::string& label, long long done, long long total)>;
void SetProgressSink(ProgressSink sink);

class Meter {
 public:
  /// `unit` names the work ("evaluations", "members", "runs"); `total` 0
  /// when unknown.
  Meter(std::string label, std::string unit, long long total, bool quiet);
  ~Meter();
  Meter(const Meter&) = delete;
  Meter& operator=(const Meter&) = delete;

  /// Whether the line is drawn: a terminal, and not quiet.
  bool Shown() const { return tty_ && !quiet_; }
  /// Whether Set is worth calling: the line is drawn, or a sink listens.
  bool Wanted() const;
  /// `done` of the total, with `extra` after the rate ("best 0.61");
  /// `fresh` of them done by this process (not replayed), for the rate.
  void Set(long long done, const std::string& extra = "", long long fresh = -1, bool force = false);
  void SetTotal(long long total) { total_ = total; }
  /// A line of its own, above the progress line.
  void Line(const std::string& text);
  /// Clears the progress line; prints "LABEL: summary" unless quiet (or
  /// nothing when `summary` is empty). Later calls do nothing.
  void Finish(const std::string& summary = "");
  /// Seconds since the meter started.
  double Elapsed() const;

 private:
  void Clear();
  std::string label_, unit_;
  long long total_;
  bool quiet_, tty_, drawn_ = false, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_{}, last_sink_{};
};

}  // namespace asmc::app
