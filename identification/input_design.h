#pragma once
/// Input design for identification (docs/identification.md, "Input
/// design"): candidate multisines, chirps and PRBS (bands, component counts,
/// mean torques, phases or bits) are simulated open loop on a plant, each
/// scored by the log-determinant of the equation-error Fisher information of
/// the base parameters (H_sum, H_diff, F_v and F_s per wheel) in relative
/// units; the best one within the torque limit (and a speed limit) wins.
/// Needs the core only, not Ceres.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/dynamics.h"
#include "core/log_recorder.h"
#include "core/simulator.h"

namespace asmc::ident {

/// The parameters the information is of, in its rows and columns.
inline constexpr const char* kDesignParams[] = {"H_sum", "H_diff", "F_v1", "F_v2", "F_s1", "F_s2"};
inline constexpr int kDesignCount = 6;

struct InputDesignOptions {
  /// The scenario's record input: the first candidate, and the base of the
  /// others (its noise keys are set aside for the design).
  RecordOptions base;
  InitialState initial;
  double duration = 60.0, rate = 100.0;
  double torque_limit = 0.0;  ///< [N m], finite and > 0
  double speed_limit = 0.0;   ///< [rad/s]; 0: none
};

struct InputDesign {
  RecordOptions record;  ///< the chosen input
  double logdet = 0.0;   ///< its log det of the relative information
  std::string text;      ///< its description
  double reference_logdet = 0.0;  ///< the scenario's own record input's
  std::size_t candidates = 0;
  std::vector<LogSample> log;      ///< the chosen input on the plant, noise-free
  Eigen::MatrixXd information;     ///< its relative Fisher information per sample
};

/// Log det of the relative equation-error information J^T J / rows of a
/// noise-free log of `plant` at sample period `dt` (-inf when singular).
double LogDetInformation(const std::vector<LogSample>& log, const WheelModel<double>& plant, double dt,
                         Eigen::MatrixXd* information = nullptr);

/// The candidate of the largest information within the limits. Throws
/// std::invalid_argument when no candidate excites every parameter within them.
InputDesign DesignInput(const WheelModel<double>& plant, const InputDesignOptions& options);

/// The one-line description of an input ("multisine 0.05-2 Hz, ...").
std::string DescribeInput(const RecordOptions& record);

}  // namespace asmc::ident
