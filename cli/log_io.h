#pragma once
/// Reading wheel logs (MODEL.md section 6) and adapting real ones: a column
/// map, surface speed to wheel speed, motor current to torque, unsigned
/// current signed by the direction of motion, uneven stamps resampled,
/// speeds from encoder angles when a log has no speed columns.

#include <map>
#include <string>
#include <vector>

#include "core/log_recorder.h"
#include "identification/differentiator.h"
#include "identification/identify.h"

namespace asmc::app {

/// Wheel torque from motor current: tau = kt * gear * eta * (I - bias).
struct CurrentToTorque {
  bool enabled = false;
  double kt = 0.0, gear = 1.0, eta = 1.0, bias = 0.0;
};

struct LogReadOptions {
  std::map<std::string, std::string> columns;   ///< log column -> file column (tau1=curR)
  std::string speed_unit = "rad/s";             ///< of the speed columns: rad/s or m/s (surface speed)
  double wheel_radius = 0.1;                    ///< for m/s -> rad/s [m]
  CurrentToTorque current;                      ///< when the torque columns hold motor currents
  bool unsigned_current = false;                ///< sign the torque by the direction of motion
  double resample = 0.0;                        ///< sample period to resample to [s]; 0 = only if uneven
  ident::DifferentiatorOptions differentiator;  ///< speeds from angles
};

/// The columns a log may have.
inline constexpr const char* kLogColumns[] = {"t", "theta1", "theta2", "omega1", "omega2", "tau1", "tau2"};

/// Parses "tau1=curR,omega1=velR"; throws InputError naming the flag.
std::map<std::string, std::string> ParseColumnMap(const std::string& text, const std::string& source);
/// Parses "KT:GEAR:ETA:BIAS"; throws InputError naming the flag.
CurrentToTorque ParseCurrentToTorque(const std::string& text, const std::string& source);

/// Reads and adapts one file; `notes` receives what was done to it. Throws
/// InputError naming the file (and line) for every problem.
ident::WheelLog ReadWheelLog(const std::string& path, const LogReadOptions& options,
                             std::vector<std::string>* notes);

}  // namespace asmc::app
