#pragma once
/// Physical parameters of the two-wheel platform (docs/equations.md section 1, paper
/// Table 1) and the reduced inertia H = N^T M N (docs/equations.md section 2).
/// SI units throughout. Wheel 1 is the right wheel, wheel 2 the left.

#include <array>
#include <string>

#include "core/contact.h"
#include "core/friction.h"
#include "core/problem.h"

namespace asmc {

struct PlatformParams {
  double r = 0.1;                              ///< wheel radius [m]
  double b = 0.15;                             ///< half the distance between the wheels [m]
  double d = 0.5;                              ///< look-ahead distance P0 -> Pc [m]
  double m_c = 94.0;                           ///< chassis mass [kg]
  double m_w = 5.0;                            ///< mass of one wheel [kg]
  double I_zzc = 6.609;                        ///< chassis yaw inertia about P0 [kg m^2]
  double I_zzw = 0.010;                        ///< wheel inertia about a vertical axis [kg m^2]
  double I_yy = 0.139;                         ///< wheel spin inertia [kg m^2]
  double a = 0.0;                              ///< chassis centre of mass ahead of P0 [m]
  std::array<double, 2> F_v{0.0, 0.0};         ///< viscous friction per wheel [N m s/rad]
  std::array<double, 2> F_s{0.0, 0.0};         ///< Coulomb friction per wheel [N m]
  std::array<double, 2> tau_offset{0.0, 0.0};  ///< constant torque offset per wheel [N m]
  /// Skid-steer turning resistance [N m]: Coulomb-type on omega1 - omega2,
  /// equal and opposite on the two wheels (core/dynamics.h); 0 = none.
  double F_turn = 0.0;
  /// The friction model (core/friction.h) by name, and every model's own
  /// parameters (the tanh width, ...), of which `friction` picks one.
  std::string friction = "coulomb";
  FrictionSet friction_models;
  /// Identified base inertia (entries of H and m_c a, as asmc identify
  /// writes them). When set, H comes from here instead of the masses.
  bool has_base_inertia = false;
  double base_h11 = 0.0, base_h12 = 0.0, base_mca = 0.0;
  /// The tyres' and casters' contact with the ground (core/contact.h): what
  /// the MuJoCo engine simulates and the traction metric reads.
  ContactParams contact;

  /// c = r / (2 b) (paper eq. 4).
  double c() const { return r / (2.0 * b); }
  /// Total mass m = m_c + 2 m_w [kg].
  double TotalMass() const { return m_c + 2.0 * m_w; }
  /// Yaw inertia I = I_zzc + m_c a^2 + 2 m_w b^2 + 2 I_zzw [kg m^2].
  double YawInertia() const { return I_zzc + m_c * a * a + 2.0 * m_w * b * b + 2.0 * I_zzw; }

  /// The friction model `friction` names, with its parameters; the exact
  /// Coulomb law for an unknown name (Validate reports it).
  Friction<double> FrictionModel() const;
  /// The tanh width of the smooth Coulomb law: > 0 selects that law, 0 the
  /// exact sign (as identification's parameter files give it) [rad/s].
  void SetCoulombWidth(double width);

  /// Empty when every parameter is physically admissible, else a message
  /// naming the first bad parameter and what is allowed (key names as in
  /// the scenario file).
  Problem Validate() const;
};

/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.81;
/// A wheel's share of the platform's weight at rest on flat ground [N]: its
/// own mass and its half of the chassis's, less what the casters carry of a
/// centre of mass `a` ahead of or behind the axle (casters at
/// contact.caster_distance).
double StaticWheelLoad(const PlatformParams& p, int wheel);
/// RunMetrics::traction_peak of a run on the reduced engine, from the peak
/// torque of each wheel and the static load split: max_i |tau_i|_max /
/// (r mu_i N_i) (infinite where a tyre has no friction and a torque).
double StaticTractionShare(const PlatformParams& p, const double torque_peak_wheel[2]);

/// Paper Table 1 nominal values, no friction.
PlatformParams PaperNominalPlatform();
/// Paper Table 2 upper values (m_c = 188, I_zzc = 13.218, I_yy = 0.278) with
/// docs/equations.md section 5 friction F_v = 0.5, F_s = 1.0 on each wheel.
PlatformParams PaperUpperPlatform();

/// The entries of the constant reduced inertia H (docs/equations.md section 2):
/// H = [h11 h12; h12 h11], plus the coefficient m_c a of the Coriolis term.
/// These are the base parameters that wheel signals can identify.
template <typename T>
struct WheelInertia {
  T h11;  ///< m r^2/4 + I c^2 + I_yy [kg m^2]
  T h12;  ///< m r^2/4 - I c^2 [kg m^2]
  T mca;  ///< m_c a [kg m]
};

WheelInertia<double> ReducedInertia(const PlatformParams& p);

/// Sets a parameter of the registry (core/plant_registry.h) by its name:
/// a key (m_c, h11, H_sum; the base entries switch the set to its base
/// inertia) or one wheel's name (F_v1, tau_offset2). False for an unknown
/// name or a per-wheel key without its wheel.
bool SetNamedParameter(PlatformParams& p, const std::string& name, double value);

}  // namespace asmc
