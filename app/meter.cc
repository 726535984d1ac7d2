#include "app/meter.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace asmc::app {
namespace {
ProgressSink& Sink() {
  static ProgressSink sink;
  return sink;
}
}  // namespace

void SetProgressSink(ProgressSink sink) { Sink() = std::move(sink); }

Meter::Meter(std::string label, std::string unit, long long total, bool quiet)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), quiet_(quiet), tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()) {}

Meter::~Meter() { Clear(); }

bool Meter::Wanted() const { return Shown() || static_cast<bool>(Sink()); }

double Meter::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Meter::Set(long long done, const std::string& extra, long long fresh, bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (Sink() && !finished_ && (now - last_sink_ >= std::chrono::milliseconds(50) || done >= total_)) {
    last_sink_ = now;
    Sink()(label_, done, total_);
  }
  if (!Shown() || finished_) return;
  if (!force && drawn_ && now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
  last_draw_ = now;
  const double dt = Elapsed();
  const double rate = dt > 0.0 ? static_cast<double>(fresh < 0 ? done : fresh) / dt : 0.0;
  std::string bar;
  char left[64] = "";
  if (total_ > 0) {
    const int width = 24;
    const long long filled = std::min<long long>(width, width * std::max(0LL, done) / total_);
    bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
          std::string(static_cast<std::size_t>(width - filled), '.') + "] ";
    if (rate > 0.0) std::snprintf(left, sizeof left, "  %.0f s left", std::max(0LL, total_ - done) / rate);
  }
  std::fprintf(stderr, "\r%s: %s%lld%s %s  %.3g/s%s%s%s   ", label_.c_str(), bar.c_str(), done,
               total_ > 0 ? ("/" + std::to_string(total_)).c_str() : "", unit_.c_str(), rate, left,
               extra.empty() ? "" : "  ", extra.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Meter::Clear() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

void Meter::Line(const std::string& text) {
  if (quiet_) return;
  Clear();
  std::fprintf(stderr, "%s: %s\n", label_.c_str(), text.c_str());
}

void Meter::Finish(const std::string& summary) {
  if (finished_) return;
  finished_ = true;
  Clear();
  if (!quiet_ && !summary.empty()) std::fprintf(stderr, "%s: %s\n", label_.c_str(), summary.c_str());
}

}  // namespace asmc::app
