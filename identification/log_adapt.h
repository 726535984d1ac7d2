#pragma once
/// Adapting real wheel logs (docs/equations.md section 6) to what identification
/// reads: a column map, surface speed to wheel speed, motor current to
/// torque, unsigned current signed by the direction of motion, uneven
/// stamps resampled, speeds differentiated from encoder angles when a log
/// has no speed columns. Reading the file is the front end's; this works on
/// the table of numbers it read.

#include <map>
#include <string>
#include <vector>

#include "identification/differentiator.h"
#include "identification/identify.h"

namespace asmc::ident {

/// Wheel torque from motor current: tau = kt * gear * eta * (I - bias).
struct CurrentToTorque {
  bool enabled = false;
  double kt = 0.0, gear = 1.0, eta = 1.0, bias = 0.0;
};

struct LogAdaptation {
  std::map<std::string, std::string> columns;  ///< log column -> file column (tau1=curR)
  std::string speed_unit = "rad/s";            ///< of the speed columns: rad/s or m/s (surface speed)
  double wheel_radius = 0.1;                   ///< for m/s -> rad/s [m]
  CurrentToTorque current;                     ///< when the torque columns hold motor currents
  bool unsigned_current = false;               ///< sign the torque by the direction of motion
  double resample = 0.0;                       ///< sample period to resample to [s]; 0 = only if uneven
  DifferentiatorOptions differentiator;        ///< speeds from angles
};

/// The columns a log may have.
inline constexpr const char* kLogColumns[] = {"t", "theta1", "theta2", "omega1", "omega2", "tau1", "tau2"};

/// A table of numbers with named columns, as read from a file.
struct LogTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  ///< one per data line
  std::vector<long> line;                 ///< the file line of each row (1-based), for messages
  int Column(const std::string& name) const;  ///< -1 when absent
  std::string HeaderList() const;             ///< "a, b, c"
};

/// The log a table holds, adapted; `notes` receives what was done to it.
/// Throws std::invalid_argument saying what is wrong (the caller adds the
/// file's name).
WheelLog AdaptLog(const LogTable& table, const std::string& name, const LogAdaptation& options,
                  std::vector<std::string>* notes);

}  // namespace asmc::ident
