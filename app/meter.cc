#include "app/meter.h"

namespace asmc::app {

Meter::Meter(const Hooks& hooks, std::string label, std::string unit, long long total)
    : hooks_(hooks), label_(std::move(label)), unit_(std::move(unit)), total_(total),
      start_(std::chrono::steady_clock::now()) {}

Meter::~Meter() {
  if (!finished_ && reported_) Report(0, "", -1, false, true);
}

double Meter::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Meter::Report(long long done, const std::string& extra, long long fresh, bool force, bool finished) {
  if (!hooks_.progress) return;
  ProgressEvent e;
  e.label = label_, e.unit = unit_, e.done = done, e.total = total_, e.fresh = fresh, e.extra = extra;
  e.elapsed = Elapsed(), e.force = force, e.finished = finished;
  hooks_.progress(e);
  reported_ = true;
}

void Meter::Set(long long done, const std::string& extra, long long fresh, bool force) {
  if (!hooks_.progress || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && reported_ && now - last_ < std::chrono::milliseconds(50) && done < total_) return;
  last_ = now;
  Report(done, extra, fresh, force, false);
}

void Meter::Line(const std::string& text) { hooks_.Line(label_ + ": " + text); }

void Meter::Finish(const std::string& summary) {
  if (finished_) return;
  finished_ = true;
  if (reported_) Report(0, "", -1, false, true);
  if (!summary.empty()) hooks_.Line(label_ + ": " + summary);
}

}  // namespace asmc::app
