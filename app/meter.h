#pragma once
/// A job's meter: the work done of a total, reported through the job's
/// Hooks (app/hooks.h) at most twenty times a second, at forced changes and
/// at the end, with lines of its own ("LABEL: text") and a summary line at
/// the end. How it shows is the front end's: on a terminal the command line
/// redraws one line with the rate and the time left (cli/terminal.h,
/// docs/files.md "Progress").

#include <chrono>
#include <string>

#include "app/hooks.h"
#include "core/scenario.h"

namespace asmc::app {

class Meter {
 public:
  /// `unit` names the work ("evaluations", "members", "runs"); `total` 0
  /// when unknown.
  Meter(const Hooks& hooks, std::string label, std::string unit, long long total);
  ~Meter();
  Meter(const Meter&) = delete;
  Meter& operator=(const Meter&) = delete;

  /// Whether Set is worth calling: someone watches the progress.
  bool Wanted() const { return static_cast<bool>(hooks_.progress); }
  bool BestLines() const { return hooks_.best_lines; }
  /// `done` of the total, with `extra` after the rate ("best 0.61");
  /// `fresh` of them done by this process (not replayed), for the rate.
  void Set(long long done, const std::string& extra = "", long long fresh = -1, bool force = false);
  void SetTotal(long long total) { total_ = total; }
  /// A line of its own, "LABEL: text".
  void Line(const std::string& text);
  /// Ends the progress; "LABEL: summary" as a line unless `summary` is
  /// empty. Later calls do nothing.
  void Finish(const std::string& summary = "");
  /// Seconds since the meter started.
  double Elapsed() const;
  const std::string& label() const { return label_; }

 private:
  void Report(long long done, const std::string& extra, long long fresh, bool force, bool finished);
  const Hooks& hooks_;
  std::string label_, unit_;
  long long total_;
  bool finished_ = false, reported_ = false;
  std::chrono::steady_clock::time_point start_, last_{};
};

/// A job's size, estimated before it starts: the member runs whose results
/// it holds at once (members times gain sets) and the control steps it
/// simulates in all.
struct JobSize {
  std::string flag;        ///< the option that sets the members ("--ensemble")
  double held_runs = 0.0;  ///< member runs whose results are held together
  double steps = 0.0;      ///< control steps of every run of the job
  double rate = 1e7;       ///< control steps one core simulates a second (StepsPerCoreSecond)
};

/// Bytes one held member run takes (its plant, seeds, metrics and the
/// bookkeeping around them): measured 0.7 to 1.4 KiB for stress, validate and
/// tune, taken at 1.5 KiB.
inline constexpr double kBytesPerHeldRun = 1536.0;
/// Control steps a second one core simulates, to say how long a job takes
/// (the reduced engine on the reference machine: 0.7e7 to 1.2e7 a core as
/// tune reports it, with the paper's and the field scenarios).
inline constexpr double kStepsPerCoreSecond = 1e7;

/// Seconds one MuJoCo step of the generated two-wheel model takes on one
/// core, by integrator (the reference machine, 30 s member runs of
/// `validate --engine mujoco`: RK4 about 20 us at 0.5 ms, Euler 0.4 and
/// implicit 0.5 of that).
inline constexpr double kMujocoStepSecondsRk4 = 2.0e-5;
inline constexpr double kMujocoStepSecondsEuler = 0.8e-5;
inline constexpr double kMujocoStepSecondsImplicit = 1.0e-5;

/// Control steps of one of the scenario's runs: its duration over its
/// control period (the middle of the range when the ensemble draws one).
double StepsPerRun(const Scenario& scenario);
/// Control steps one core simulates a second with the scenario's plant
/// engine: kStepsPerCoreSecond on the reduced engine; on MuJoCo the
/// inverse of its steps per control period times a step's time.
double StepsPerCoreSecond(const Scenario& scenario);

/// Refuses (InputError naming `size.flag`) a job whose held runs need more
/// memory than this machine has available (MemAvailable). Returns the note
/// a job of more than ten minutes gives of its time on this machine's
/// cores (empty for a shorter one), for the job to print with its notes.
std::string CheckJobSize(const JobSize& size);

}  // namespace asmc::app
