#pragma once
/// Sliding mode controllers with partial feedback linearization at the
/// look-ahead point Pc (MODEL.md section 4, paper eqs. 26-37).
///
/// A controller is an immutable description; the adaptive gains live in a
/// ControllerState owned by the caller. Step() allocates nothing.

#include <array>
#include <memory>
#include <string>

#include "core/dynamics.h"
#include "core/lanes.h"
#include "core/platform.h"
#include "core/trajectory.h"

namespace asmc {

enum class Switching { kSign, kSat, kTanh };
enum class ControllerType {
  kAsmc,           ///< paper's law: mu unbounded, k = clamp(mu) (eqs. 36-37)
  kAsmcProjected,  ///< mu itself clamped to [K_min, K_max] after each update
  kSmc,            ///< classic sliding mode control with fixed gains k
};

const char* ToString(Switching s);
const char* ToString(ControllerType t);
/// Parse "sign" | "sat" | "tanh"; returns false on anything else.
bool ParseSwitching(const std::string& text, Switching* out);
/// Parse "asmc" | "asmc-projected" | "smc".
bool ParseControllerType(const std::string& text, ControllerType* out);

/// Switching function sw(s): sign(s), sat(s / width) or tanh(s / width).
inline double SwitchingFunction(Switching kind, double width, double s) {
  switch (kind) {
    case Switching::kSign:
      return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
    case Switching::kSat: {
      const double u = s / width;
      return u > 1.0 ? 1.0 : (u < -1.0 ? -1.0 : u);
    }
    case Switching::kTanh:
      return Tanh(s / width);
  }
  return 0.0;
}

struct ControllerConfig {
  ControllerType type = ControllerType::kAsmc;
  std::array<double, 2> lambda{1.0, 1.0};     ///< Lambda = diag(lambda) [1/s] (eq. 27)
  std::array<double, 2> gamma{3.0, 4.0};      ///< adaptation rate [1/m] (eq. 36)
  std::array<double, 2> epsilon{0.02, 0.02};  ///< adaptation threshold on |s| [m/s] (eq. 36)
  std::array<double, 2> k_init{15.0, 20.0};   ///< mu(0) [m/s^2]
  std::array<double, 2> k_min{10.0, 20.0};    ///< K_min [m/s^2] (eq. 37)
  std::array<double, 2> k_max{20.0, 25.0};    ///< K_max [m/s^2] (eq. 37)
  std::array<double, 2> k{20.0, 25.0};        ///< fixed gains of the classic SMC [m/s^2]
  Switching switching = Switching::kSign;
  double width = 0.05;                 ///< boundary-layer width for sat/tanh [m/s]
  bool friction_compensation = false;  ///< add the nominal friction tau_f_hat(omega)

  /// Empty when valid, else "key: what is allowed (got value)".
  std::string Validate() const;
};

/// What the sliding-mode torque needs, shared by every lane: the nominal
/// model, the tracked point and the surface.
struct SlidingModeModel {
  WheelModel<double> nominal;
  double r = 0.0, c = 0.0, d = 0.0;
  double lambda[2] = {1.0, 1.0};
  Switching switching = Switching::kSign;
  double width = 0.05;
  double inv_width = 20.0;  ///< 1 / width: the switching function multiplies
  bool compensate = false;
  static SlidingModeModel Make(const ControllerConfig& cfg, const PlatformParams& nominal);
};

/// What the controller keeps between steps.
struct ControllerState {
  double mu[2] = {0.0, 0.0};  ///< adaptation variable of eq. 36 [m/s^2]
};

/// One step's output. tau is what the controller commands for [t, t+Ts).
struct ControlOutput {
  double tau[2];  ///< wheel torques [N m]
  double e[2];    ///< tracking error y - y_d [m]
  double s[2];    ///< sliding variable s = e_dot + Lambda e (eq. 26) [m/s]
  double k[2];    ///< switching gain used in this step [m/s^2]
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void Reset(ControllerState& state) const = 0;
  /// Reads the measured state at t and the reference, writes the torques for
  /// [t, t+Ts), then advances the gain adaptation by one Euler step of Ts.
  virtual void Step(const double x[kStateSize], const ReferencePoint& ref, double Ts, ControllerState& state,
                    ControlOutput& out) const = 0;
  /// True when the gains adapt between bounds (so time at bounds is meaningful).
  virtual bool AdaptsGains() const = 0;
  virtual const ControllerConfig& config() const = 0;
  /// Look-ahead distance d of the tracked point Pc [m].
  virtual double look_ahead() const = 0;
  /// The nominal model and surface the torque is computed with.
  virtual const SlidingModeModel& model() const = 0;
};

/// Builds the controller a config describes, using the nominal model
/// (geometry, H0, C0 and, with friction_compensation, its F_v and F_s).
/// Throws std::invalid_argument on an invalid config or model.
std::unique_ptr<Controller> MakeController(const ControllerConfig& config, const PlatformParams& nominal);

}  // namespace asmc
