#pragma once
/// Recording wheel logs from a known plant, so identification can be tested
/// against the truth: an exciting input (multisine or chirp torques, open
/// loop, or closed-loop tracking), sampled at a log rate with encoder
/// quantisation and sensor noise. The log format is docs/equations.md section 6.

#include "core/named.h"
#include "core/problem.h"
#include <cstdint>
#include <string>
#include <vector>

#include "core/controller.h"
#include "core/dynamics.h"
#include "core/simulator.h"
#include "core/trajectory.h"

namespace asmc {

enum class ExcitationType { kMultisine, kChirp, kPrbs, kClosedLoop };
inline constexpr std::array<Named<ExcitationType>, 4> kExcitationTypeNames = {
    {{"multisine", ExcitationType::kMultisine},
     {"chirp", ExcitationType::kChirp},
     {"prbs", ExcitationType::kPrbs},
     {"closed-loop", ExcitationType::kClosedLoop}}};
const char* ToString(ExcitationType t);
bool ParseExcitationType(const std::string& text, ExcitationType* out);

struct RecordOptions {
  ExcitationType excitation = ExcitationType::kMultisine;
  /// Open-loop torque scale A [N m]. Multisine: A / sqrt(K) times the sum of K
  /// unit sines (RMS A / sqrt(2)); chirp: A sin(...); prbs: +-A, a seeded
  /// random sign per wheel held for 1 / (2 f_max) (f_min unused).
  double amplitude = 20.0;
  double f_min = 0.1, f_max = 5.0;  ///< excitation band [Hz]
  int components = 12;              ///< multisine sines, log-spaced in the band
  double offset[2] = {0.0, 0.0};    ///< constant torque added on each wheel [N m]
  double sample_rate = 1000.0;      ///< log rate [Hz]; the torque is held between samples
  double duration = 60.0;           ///< [s]
  int substeps = 4;                 ///< RK4 steps per log sample (open loop)
  double encoder_counts = 0.0;      ///< counts per wheel revolution; 0 = exact angles
  double speed_noise = 0.0;         ///< Gaussian noise on omega [rad/s]
  double speed_quantum = 0.0;       ///< quantisation step of the logged omega [rad/s]; 0 = none
  double torque_noise = 0.0;        ///< Gaussian noise on the logged torque [N m]
  std::uint64_t seed = 1;           ///< phases and noise
  Problem Validate() const;
};

/// One logged sample, SI units.
struct LogSample {
  double t;
  double theta[2], omega[2], tau[2];
  double x, y, phi;
};
inline constexpr const char* kRecordedLogHeader = "t,theta1,theta2,omega1,omega2,tau1,tau2,x,y,phi";

/// Open-loop excitation torque of wheel i at time t (before the hold).
double ExcitationTorque(const RecordOptions& options, int wheel, double t);

/// Open loop: multisine, chirp or PRBS torques held over each sample, plant
/// integrated by RK4. Throws std::invalid_argument on invalid options.
std::vector<LogSample> RecordOpenLoop(const WheelModel<double>& plant, const RecordOptions& options,
                                      const InitialState& initial);

/// Closed loop: the controller tracks the trajectory (simulation options as
/// given, control period = 1 / sample rate); the log holds the state the
/// controller read and the applied torque at every control step. The
/// simulation's encoders are left out (the record's own sensor model
/// quantises the log); with events, `after` is the plant after them.
std::vector<LogSample> RecordClosedLoop(const WheelModel<double>& plant, const Controller& controller,
                                        const Trajectory& trajectory, SimOptions simulation,
                                        const MetricsOptions& metrics, const RecordOptions& options,
                                        const InitialState& initial, const WheelModel<double>* after = nullptr);

/// Quantisation and noise of the logged signals (applied by both recorders).
void ApplySensorModel(const RecordOptions& options, std::vector<LogSample>& log);

}  // namespace asmc
