#include "app/meter.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/errors.h"
#include "core/format.h"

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

namespace {

/// MemAvailable of /proc/meminfo in bytes; 0 when it cannot be read.
double AvailableMemory() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("MemAvailable:", 0) == 0) {
      std::istringstream fields(line.substr(13));
      double kib = 0.0;
      if (fields >> kib) return kib * 1024.0;
    }
  return 0.0;
}

std::string Bytes(double b) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int k = 0;
  while (b >= 1024.0 && k < 4) b /= 1024.0, ++k;
  return FormatNumber(b < 10 ? "%.1f " : "%.0f ", b) + unit[k];
}

std::string Duration(double s) {
  if (s < 3600.0) return FormatNumber("%.0f min", s / 60.0);
  if (s < 86400.0 * 2) return FormatNumber("%.1f h", s / 3600.0);
  return FormatNumber("%.0f days", s / 86400.0);
}

}  // namespace

/// The control period of a typical run: the middle of the range when the
/// ensemble draws one.
double TypicalControlPeriod(const Scenario& scenario) {
  const auto& drawn = scenario.ensemble.control_period;
  return scenario.ensemble.DrawsControlPeriod() ? 0.5 * (drawn.lo + drawn.hi) : scenario.simulation.control_period;
}

double StepsPerRun(const Scenario& scenario) {
  const double ts = TypicalControlPeriod(scenario);
  return ts > 0.0 ? scenario.simulation.duration / ts : 0.0;
}

double StepsPerCoreSecond(const Scenario& scenario) {
  if (scenario.contact.engine != PlantEngine::kMujoco) return kStepsPerCoreSecond;
  const double ts = TypicalControlPeriod(scenario);
  // A drawn period's middle need not be a whole number of a given timestep.
  const double timestep = scenario.contact.timestep;
  const double steps = timestep > 0.0 ? std::max(1.0, std::ceil(ts / timestep - 1e-9))
                                      : static_cast<double>(scenario.contact.StepsPer(ts));
  const std::string& integrator = scenario.contact.integrator;
  const double step = integrator == "Euler"      ? kMujocoStepSecondsEuler
                      : integrator == "implicit" ? kMujocoStepSecondsImplicit
                                                 : kMujocoStepSecondsRk4;
  return 1.0 / (steps * step);
}

std::string CheckJobSize(const JobSize& size) {
  const double need = size.held_runs * kBytesPerHeldRun;
  const double have = AvailableMemory();
  if (have > 0.0 && need > 0.9 * have)
    throw InputError(size.flag + ": " + FormatNumber("%.4g", size.held_runs) + " member runs held at once need about " +
                     Bytes(need) + " (" + Bytes(kBytesPerHeldRun) + " each); this machine has " + Bytes(have) +
                     " available: use fewer members");
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const double seconds = size.steps / (size.rate * cores);
  if (!std::isfinite(seconds) || seconds <= 600.0) return "";
  return FormatNumber("this job simulates about %.2g control steps: about ", size.steps) + Duration(seconds) +
         " on this machine's " + std::to_string(cores) + " core" + (cores == 1 ? "" : "s") +
         FormatNumber(" at %.2g steps/s each (the meter shows the time left as it goes)", size.rate);
}

}  // namespace asmc::app
