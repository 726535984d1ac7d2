#pragma once
/// Sliding mode controllers with partial feedback linearization at the
/// look-ahead point Pc (docs/equations.md section 4, paper eqs. 26-37).
///
/// A controller is an immutable description; the adaptive gains live in a
/// ControllerState owned by the caller. Step() allocates nothing.

#include <array>
#include <memory>
#include <string>

#include "core/named.h"
#include "core/dynamics.h"
#include "core/lanes.h"
#include "core/laws.h"
#include "core/platform.h"
#include "core/trajectory.h"

namespace asmc {

enum class Switching { kSign, kSat, kTanh };
/// Every switching function, in the order messages list them.
inline constexpr std::array<Switching, 3> kSwitchings = {Switching::kSign, Switching::kSat, Switching::kTanh};
inline constexpr std::array<Named<Switching>, 3> kSwitchingNames = {
    {{"sign", Switching::kSign}, {"sat", Switching::kSat}, {"tanh", Switching::kTanh}}};

const char* ToString(Switching s);
/// Parses one of the names ToString gives; false on anything else.
bool ParseSwitching(const std::string& text, Switching* out);
/// "sign, sat, tanh": the names, for "must be one of ..." messages.
std::string SwitchingNameList();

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

/// A controller: the sliding surface and feedback linearisation every law
/// shares, and the parameters of every law (core/laws.h), of which `type`
/// picks the one that runs.
struct ControllerConfig {
  std::string type = "asmc";               ///< a law's name: asmc, asmc-projected, smc, ...
  std::array<double, 2> lambda{1.0, 1.0};  ///< Lambda = diag(lambda) [1/s] (eq. 27)
  Switching switching = Switching::kSign;
  double width = 0.05;                 ///< boundary-layer width for sat/tanh [m/s]
  bool friction_compensation = false;  ///< add the nominal friction tau_f_hat(omega)
  LawSet laws;                         ///< every law's parameters

  template <typename L>
  L& law() {
    return std::get<L>(laws);
  }
  template <typename L>
  const L& law() const {
    return std::get<L>(laws);
  }
  /// The law `type` names, with its parameters. Throws std::invalid_argument
  /// for an unknown name.
  LawVariant Active() const;

  /// Empty when valid, else the problem and its key.
  Problem Validate() const;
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

/// What a controller keeps between steps: its law's state.
struct ControllerState {
  Laws::StateVariant<double> law;
};

/// One step's output. tau is what the controller commands for [t, t+Ts).
struct ControlOutput {
  double tau[2];  ///< wheel torques [N m]
  double e[2];    ///< tracking error y - y_d [m]
  double s[2];    ///< sliding variable s = e_dot + Lambda e (eq. 26) [m/s]
  double k[2];    ///< switching gain used in this step [m/s^2]
};

/// A controller built for one nominal model. Immutable; the state lives in
/// a ControllerState owned by the caller. Step() allocates nothing.
class Controller {
 public:
  /// Throws std::invalid_argument on an invalid config or model.
  Controller(const ControllerConfig& config, const PlatformParams& nominal);
  void Reset(ControllerState& state) const;
  /// Reads the measured state at t and the reference, writes the torques for
  /// [t, t+Ts), then advances the law's state by one step of Ts.
  void Step(const double x[kStateSize], const ReferencePoint& ref, double Ts, ControllerState& state,
            ControlOutput& out) const;
  /// True when the gains adapt between bounds (so time at bounds is meaningful).
  bool AdaptsGains() const;
  const ControllerConfig& config() const { return config_; }
  const LawVariant& law() const { return law_; }
  /// The nominal model and surface the torque is computed with.
  const SlidingModeModel& model() const { return model_; }
  /// Look-ahead distance d of the tracked point Pc [m].
  double look_ahead() const { return model_.d; }

 private:
  ControllerConfig config_;
  LawVariant law_;
  SlidingModeModel model_;
};

/// The value of a parameter of a config's channel by name: the surface's
/// `lambda` and `width`, or one its law (`type`) declares; false when there
/// is none.
bool ControllerParameter(const ControllerConfig& c, const std::string& name, int channel, double* out);
/// Sets it; false when there is no such parameter.
bool SetControllerParameter(ControllerConfig& c, const std::string& name, int channel, double value);

/// Builds the controller a config describes, using the nominal model
/// (geometry, H0, C0 and, with friction_compensation, its F_v and F_s).
/// Throws std::invalid_argument on an invalid config or model.
std::unique_ptr<Controller> MakeController(const ControllerConfig& config, const PlatformParams& nominal);

}  // namespace asmc
