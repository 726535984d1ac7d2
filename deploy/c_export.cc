// The controller of a gain set as dependency-free C99 (docs/deploy.md).
// The header carries the law, its gains, the nominal model, the surface and
// the torque limit as constants; a replay file of a simulator run under the
// same conditions, and a C program that replays it through the header,
// prove that the exported controller is the simulated one.

#include "deploy/c_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "core/controller.h"
#include "core/simulator.h"
#include "core/trajectory.h"
#include "core/wire.h"

namespace asmc::deploy {
namespace {

/// A double as a C literal that reads back to the same double.
std::string Lit(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return "ASMC_R(" + s + ")";
}

/// Text safe inside a C comment, one line.
std::string CommentText(std::string s) {
  for (std::size_t at = s.find("*/"); at != std::string::npos; at = s.find("*/", at)) s.replace(at, 2, "* /");
  for (char& c : s)
    if (c == '\n' || c == '\r' || static_cast<unsigned char>(c) < 0x20) c = ' ';
  return s;
}

/// The 64-bit FNV-1a hash of a file's bytes (core/wire.h), as 16 hex digits.
std::string FileFingerprint(const std::string& text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(wire::Fingerprint(text)));
  return buf;
}

/// The law's state members, reset, gain, switching term and advance, in C;
/// "{i}" stands for the channel. The step's locals are k{i}, s{i}, sw{i}
/// and ts; a law's constants are ASMC_<PARAMETER>_{i}.
struct LawCode {
  std::string state;    ///< the struct's members
  std::string reset;    ///< body of init
  std::string gain;     ///< the gain of channel {i}, from c
  std::string term;     ///< the switching term us{i}
  std::string advance;  ///< the state's update
};

/// `text` with every "{i}" replaced by the channel.
std::string ForChannel(std::string text, int i) {
  const std::string idx = std::to_string(i);
  for (std::size_t at = text.find("{i}"); at != std::string::npos; at = text.find("{i}", at + idx.size()))
    text.replace(at, 3, idx);
  return text;
}

/// A law of the registry (core/laws.h) without its C code here stops the
/// build with this message, naming what to write.
template <typename L>
LawCode CodeOf(const L&) {
  static_assert(sizeof(L) == 0,
                "deploy/c_export.cc: this law has no C code: write its CodeOf specialisation (state, reset, gain, "
                "term, advance; docs/architecture.md, recipe 'A control law')");
  return {};
}

template <>
LawCode CodeOf(const AsmcLaw& law) {
  LawCode c;
  c.state =
      "  asmc_real mu[2]; /* adaptation variable of eq. 36 [m/s^2] */\n"
      "  asmc_real filter[2]; /* the filtered |s| [m/s] or u_eq [m/s^2] of the variants */\n";
  for (int i = 0; i < 2; ++i) {
    const double start =
        law.projected ? std::clamp(law.k_init[i], law.k_min[i], law.k_max[i]) : law.k_init[i];
    c.reset += "  c->mu[" + std::to_string(i) + "] = " + Lit(start) + ";\n";
    c.reset += "  c->filter[" + std::to_string(i) + "] = ASMC_R(0.0);\n";
  }
  c.gain = "asmc_clamp(c->mu[{i}], ASMC_K_MIN_{i}, ASMC_K_MAX_{i})";
  c.term = "-(k{i} * sw{i})";
  std::string update;
  switch (law.variant) {
    case AsmcLaw::kEquivalent:
      update =
          "    const asmc_real blend = ts / (ASMC_S_FILTER_{i} + ts);\n"
          "    c->filter[{i}] = c->filter[{i}] + blend * (k{i} * sw{i} - c->filter[{i}]);\n"
          "    const asmc_real delta = c->mu[{i}] - ASMC_FABS(c->filter[{i}]) * (ASMC_R(1.0) / "
          "ASMC_UEQ_RATIO_{i}) - "
          "ASMC_UEQ_MARGIN_{i};\n"
          "    const asmc_real dir = delta > ASMC_R(0.0) ? ASMC_R(1.0) : (delta < ASMC_R(0.0) ? ASMC_R(-1.0) "
          ": "
          "ASMC_R(0.0));\n"
          "    asmc_real next = c->mu[{i}] - ts * ASMC_UEQ_RATE_{i} * dir;\n";
      break;
    case AsmcLaw::kFiltered:
      update =
          "    const asmc_real blend = ts / (ASMC_S_FILTER_{i} + ts);\n"
          "    c->filter[{i}] = c->filter[{i}] + blend * (ASMC_FABS(s{i}) - c->filter[{i}]);\n"
          "    const asmc_real f = c->filter[{i}];\n"
          "    const asmc_real dir = f > ASMC_EPSILON_{i} ? ASMC_R(1.0) : (f < ASMC_EPSILON_{i} ? "
          "ASMC_R(-1.0) : "
          "ASMC_R(0.0));\n"
          "    asmc_real next = c->mu[{i}] + ts * ASMC_GAMMA_{i} * f * dir;\n";
      break;
    default:
      update =
          "    const asmc_real as = ASMC_FABS(s{i});\n"
          "    const asmc_real dir = as > ASMC_EPSILON_{i} ? ASMC_R(1.0) : (as < ASMC_EPSILON_{i} ? "
          "ASMC_R(-1.0) : "
          "ASMC_R(0.0));\n"
          "    asmc_real next = c->mu[{i}] + ts * ASMC_GAMMA_{i} * as * dir;\n";
  }
  c.advance =
      "  {\n" + update +
      std::string(law.projected ? "    next = asmc_clamp(next, ASMC_K_MIN_{i}, ASMC_K_MAX_{i});\n" : "") +
      "    c->mu[{i}] = next;\n"
      "  }\n";
  return c;
}

template <>
LawCode CodeOf(const AdaptiveSuperTwistingLaw& law) {
  LawCode c;
  c.state =
      "  asmc_real alpha[2]; /* the adapted k1 [m^0.5/s^1.5] */\n"
      "  asmc_real v[2]; /* the integral term [m/s^2] */\n";
  for (int i = 0; i < 2; ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    c.reset += "  c->alpha" + at + " = " +
               Lit(std::clamp(law.alpha_init[i], law.alpha_min[i], law.alpha_max[i])) + ";\n  c->v" + at +
               " = ASMC_R(0.0);\n";
  }
  c.gain = "c->alpha[{i}]";
  c.term = "c->v[{i}] - k{i} * ASMC_SQRT(ASMC_FABS(s{i})) * sw{i}";
  c.advance =
      "  {\n"
      "    c->v[{i}] = c->v[{i}] - ts * ASMC_BETA_RATIO_{i} * c->alpha[{i}] * sw{i};\n"
      "    const asmc_real gap = ASMC_FABS(s{i}) - ASMC_AST_THRESHOLD_{i};\n"
      "    const asmc_real dir = gap > ASMC_R(0.0) ? ASMC_R(1.0) : (gap < ASMC_R(0.0) ? ASMC_R(-1.0) : "
      "ASMC_R(0.0));\n"
      "    c->alpha[{i}] = asmc_clamp(c->alpha[{i}] + ts * ASMC_ALPHA_RATE_{i} * dir, ASMC_ALPHA_MIN_{i}, "
      "ASMC_ALPHA_MAX_{i});\n"
      "  }\n";
  return c;
}

template <>
LawCode CodeOf(const SmcLaw&) {
  LawCode c;
  c.state = "  asmc_real unused; /* fixed gains: no state (C99 has no empty struct) */\n";
  c.reset = "  c->unused = ASMC_R(0.0);\n";
  c.gain = "ASMC_K_{i}";
  c.term = "-(k{i} * sw{i})";
  return c;
}

template <>
LawCode CodeOf(const SuperTwistingLaw&) {
  LawCode c;
  c.state = "  asmc_real v[2]; /* the integral term [m/s^2] */\n";
  c.reset = "  c->v[0] = ASMC_R(0.0);\n  c->v[1] = ASMC_R(0.0);\n";
  c.gain = "ASMC_ALPHA_{i}";
  c.term = "c->v[{i}] - k{i} * ASMC_SQRT(ASMC_FABS(s{i})) * sw{i}";
  c.advance = "  c->v[{i}] = c->v[{i}] - ts * ASMC_BETA_{i} * sw{i};\n";
  return c;
}

/// The constants a law's code reads, ASMC_<PARAMETER>_0 and _1.
template <typename L>
std::string LawConstants(const L& law) {
  std::string out;
  for (const auto& p : L::kParameters) {
    std::string upper = p.name;
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    for (int i = 0; i < 2; ++i)
      out += "#define ASMC_" + upper + "_" + std::to_string(i) + " " + Lit((law.*p.value)[i]) + " /* " +
             p.name + "[" + std::to_string(i) + "] [" + p.unit + "] */\n";
  }
  return out;
}

/// The nominal friction's level for wheel I, in C, for compensation.
std::string FrictionLevel(const WheelModel<double>& nominal, int i) {
  const std::string w = "w" + std::to_string(i), fs = Lit(nominal.fs[i]);
  return VisitFriction(nominal.friction, [&](const auto& f) -> std::string {
    using F = std::remove_cvref_t<decltype(f)>;
    if constexpr (std::is_same_v<F, ExactCoulomb<double>>) {
      return fs + " * asmc_sign(" + w + ")";
    } else if constexpr (std::is_same_v<F, SmoothCoulomb<double>>) {
      return fs + " * ASMC_TANH(" + w + " / " + Lit(f.width) + ")";
    } else if constexpr (std::is_same_v<F, StribeckFriction<double>>) {
      const std::string u = "(" + w + " / " + Lit(f.speed) + ")";
      return "(" + fs + " + (" + Lit(f.static_level[static_cast<std::size_t>(i)]) + " - " + fs +
             ") * ASMC_EXP(-(" + u + " * " + u + "))) * asmc_sign(" + w + ")";
    } else {
      static_assert(sizeof(F) == 0,
                    "a friction model of core/friction.h needs its C level here (FrictionLevel)");
      return {};
    }
  });
}

/// sin and cos of the heading: in double, the simulator's own kernel
/// (core/lanes.h: Cody-Waite reduction by pi/2, the fdlibm polynomials),
/// faster than two calls of <math.h> and the same to about an ulp; in
/// float, sinf and cosf.
constexpr const char* kSinCos =
    R"(/* sin and cos together: in double, Cody-Waite reduction by pi/2 and the fdlibm kernel
 * polynomials on [-pi/4, pi/4] (the simulator's, core/lanes.h, about an ulp for |x| < 1e6,
 * evaluated with a shorter dependency chain); in float, sinf and cosf. Needs IEEE double
 * arithmetic without -ffast-math. */
static inline void asmc_sincos(asmc_real x, asmc_real *s, asmc_real *c) {
  const double xd = (double)x;
  double kd, k, r, z, z2, z4, sr, cr;
  if (ASMC_SINGLE || !(fabs(xd) < 1e6)) {
    *s = ASMC_SIN(x);
    *c = ASMC_COS(x);
    return;
  }
  kd = xd * 6.36619772367581382433e-01 + 6755399441055744.0;
  k = kd - 6755399441055744.0;
  r = ((xd - k * 1.57079632673412561417e+00) - k * 6.07710050630396597660e-11) - k * 2.02226624871116645580e-21;
  z = r * r;
  /* The kernel polynomials by Estrin's scheme (three levels, not six). */
  z2 = z * z;
  z4 = z2 * z2;
  sr = r + r * z *
               ((-1.66666666666666324348e-01 + z * 8.33333333332248946124e-03) +
                z2 * (-1.98412698298579493134e-04 + z * 2.75573137070700676789e-06) +
                z4 * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10));
  cr = 1.0 - 0.5 * z +
       z2 * ((4.16666666666666019037e-02 + z * -1.38888888888741095749e-03) +
             z2 * (2.48015872894767294178e-05 + z * -2.75573143513906633035e-07) +
             z4 * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11));
  switch ((long long)k & 3) {
    case 0: *s = (asmc_real)sr; *c = (asmc_real)cr; break;
    case 1: *s = (asmc_real)cr; *c = (asmc_real)-sr; break;
    case 2: *s = (asmc_real)-sr; *c = (asmc_real)-cr; break;
    default: *s = (asmc_real)-cr; *c = (asmc_real)sr; break;
  }
}
)";

std::string SwitchingCode(const SlidingModeModel& m, int i) {
  const std::string s = "s" + std::to_string(i);
  switch (m.switching) {
    case Switching::kSign:
      return "asmc_sign(" + s + ")";
    case Switching::kSat:
      return "asmc_sat(" + s + " * " + Lit(m.inv_width) + ")";
    case Switching::kTanh:
      return "ASMC_TANH(" + s + " * " + Lit(m.inv_width) + ")";
  }
  return "ASMC_R(0.0)";
}

}  // namespace

std::string ControllerHeader(const Scenario& sc, const ExportSource& in) {
  const Controller ctl(sc.controller, sc.nominal);
  const SlidingModeModel& m = ctl.model();
  std::ostringstream h;
  h << "/* asmc_controller.h: the " << sc.controller.type << " controller of " << CommentText(in.gains_path)
    << ", exported by asmc " << ASMC_VERSION << " (docs/deploy.md).\n"
    << " *\n"
    << " * Gain file fingerprint (64-bit FNV-1a of its bytes): " << FileFingerprint(in.gains_text) << "\n"
    << " * Scenario: " << CommentText(sc.name) << " (" << CommentText(in.scenario) << ")\n"
    << " * Law: " << sc.controller.type << ", switching " << ToString(sc.controller.switching);
  if (sc.controller.switching != Switching::kSign) h << " (width " << sc.controller.width << " m/s)";
  h << ", friction compensation " << (m.compensate ? "on" : "off") << "\n"
    << " * Control period it was tuned and validated at: " << sc.simulation.control_period << " s"
    << (sc.simulation.delay > 0 ? ", torque applied " + std::to_string(sc.simulation.delay) +
                                      " sample(s) late (the drive's delay, not the controller's)"
                                : std::string())
    << "\n";
  if (std::isfinite(sc.simulation.torque_limit))
    h << " * Torque limit: +-" << sc.simulation.torque_limit
      << " N m per wheel, applied by asmc_controller_step\n";
  if (!in.conditions.empty()) {
    h << " * Conditions it was tuned under:\n";
    for (const auto& [key, value] : in.conditions) {
      const std::string text = value.size() > 100 ? value.substr(0, 97) + "..." : value;
      h << " *   " << CommentText(key) << ": " << CommentText(text) << "\n";
    }
  }
  if (!in.findings.empty()) {
    h << " * Findings of its tuning:\n";
    for (const auto& f : in.findings) h << " *   - " << CommentText(f) << "\n";
  }
  h << " *\n"
    << " * C99, <math.h> only: no heap, no globals, no I/O. Build with -DASMC_REAL=float for single\n"
    << " * precision. Units: m, rad, s, N m; wheel 1 is the right wheel.\n"
    << " */\n"
    << "#ifndef ASMC_CONTROLLER_H\n#define ASMC_CONTROLLER_H\n\n#include <math.h>\n\n"
    << "#ifndef ASMC_REAL\n#define ASMC_REAL double\n#endif\n"
    << "typedef ASMC_REAL asmc_real;\n"
    << "#define ASMC_R(v) ((asmc_real)(v))\n"
    << "/* Single-precision builds call the float functions of <math.h>. */\n"
    << "#define ASMC_SINGLE (sizeof(asmc_real) == sizeof(float))\n"
    << "#define ASMC_FN(fd, ff, x) (ASMC_SINGLE ? (asmc_real)ff((float)(x)) : (asmc_real)fd((double)(x)))\n"
    << "#define ASMC_SIN(x) ASMC_FN(sin, sinf, x)\n#define ASMC_COS(x) ASMC_FN(cos, cosf, x)\n"
    << "#define ASMC_TANH(x) ASMC_FN(tanh, tanhf, x)\n#define ASMC_SQRT(x) ASMC_FN(sqrt, sqrtf, x)\n"
    << "#define ASMC_EXP(x) ASMC_FN(exp, expf, x)\n#define ASMC_FABS(x) ASMC_FN(fabs, fabsf, x)\n"
    << "#define ASMC_EXPM1(x) ASMC_FN(expm1, expm1f, x)\n\n";
  // Constants: the surface, the nominal model, the law.
  h << "/* Look-ahead point and surface */\n"
    << "#define ASMC_HALF_R " << Lit(0.5 * m.r) << " /* r / 2 [m] */\n"
    << "#define ASMC_R_WHEEL " << Lit(m.r) << " /* wheel radius r [m] */\n"
    << "#define ASMC_C " << Lit(m.c) << " /* r / (2 b) [-] */\n"
    << "#define ASMC_D " << Lit(m.d) << " /* look-ahead distance d [m] */\n"
    << "#define ASMC_CD " << Lit(m.c * m.d) << " /* c d [m] */\n"
    << "#define ASMC_INV_DET " << Lit(1.0 / (-2.0 * (0.5 * m.r) * (m.c * m.d)))
    << " /* 1 / det J [1/m^2] */\n"
    << "#define ASMC_LAMBDA_0 " << Lit(m.lambda[0]) << " /* Lambda [1/s] */\n"
    << "#define ASMC_LAMBDA_1 " << Lit(m.lambda[1]) << "\n"
    << "/* Nominal model (the controller's H0, C0) */\n"
    << "#define ASMC_H11 " << Lit(m.nominal.h11) << " /* [kg m^2] */\n"
    << "#define ASMC_H12 " << Lit(m.nominal.h12) << " /* [kg m^2] */\n"
    << "#define ASMC_MCA " << Lit(m.nominal.mca) << " /* m_c a [kg m] */\n"
    << "/* Law " << sc.controller.type << " */\n";
  const LawCode code = VisitLaw(ctl.law(), [&](const auto& law) {
    h << LawConstants(law);
    return CodeOf(law);
  });
  const bool limited = std::isfinite(sc.simulation.torque_limit);
  if (limited) h << "#define ASMC_TORQUE_LIMIT " << Lit(sc.simulation.torque_limit) << " /* [N m] */\n";
  const EncoderOptions& enc = sc.simulation.encoder;
  if (enc.Enabled()) {
    // The simulator's estimate (core/closed_loop.h, ReadEncoders): the
    // backward difference of the counts over ts, through a first-order
    // filter of gain 1 - exp(-2 pi f ts), the first step keeping the start.
    h << "/* Wheel encoders, as the gain set was tuned with them */\n"
      << "#define ASMC_ENC_TICKS " << enc.ticks << " /* counts per wheel revolution */\n"
      << "#define ASMC_ENC_TICK " << Lit(2.0 * std::numbers::pi / enc.ticks) << " /* one count [rad] */\n"
      << "#define ASMC_ENC_RATE " << Lit(-2.0 * 3.14159265358979323846 * enc.bandwidth)
      << " /* -2 pi f, f = " << enc.bandwidth << " Hz the speed filter's bandwidth [1/s]"
      << (enc.bandwidth > 0.0 ? "" : "; 0: the raw difference") << " */\n"
      << "#define ASMC_ENC_OMEGA0_0 " << Lit(sc.initial.omega[0]) << " /* the estimate's start [rad/s] */\n"
      << "#define ASMC_ENC_OMEGA0_1 " << Lit(sc.initial.omega[1]) << "\n";
  }
  h << "\n/* The law's state: declare one per controller and call asmc_controller_init. */\n"
    << "typedef struct asmc_controller asmc_controller;\nstruct asmc_controller {\n"
    << code.state
    << (enc.Enabled() ? "  long enc_last[2];       /* the counts at the last step */\n"
                        "  asmc_real enc_speed[2]; /* the wheel speed estimate [rad/s] */\n"
                        "  int enc_started;        /* a count has been read */\n"
                        "  asmc_real enc_ts, enc_gain; /* the filter's gain at the period enc_ts */\n"
                      : "")
    << "};\n\n"
    << "static inline asmc_real asmc_sign(asmc_real v) {\n"
    << "  return v > ASMC_R(0.0) ? ASMC_R(1.0) : (v < ASMC_R(0.0) ? ASMC_R(-1.0) : ASMC_R(0.0));\n}\n"
    << "static inline asmc_real asmc_sat(asmc_real u) {\n"
    << "  return u > ASMC_R(1.0) ? ASMC_R(1.0) : (u < ASMC_R(-1.0) ? ASMC_R(-1.0) : u);\n}\n"
    << "static inline asmc_real asmc_clamp(asmc_real v, asmc_real lo, asmc_real hi) {\n"
    << "  return v < lo ? lo : (v > hi ? hi : v);\n}\n"
    << kSinCos << "\n"
    << "/* The law's state at its initial values. */\n"
    << "static inline void asmc_controller_init(asmc_controller *c) {\n"
    << code.reset
    << (enc.Enabled() ? "  c->enc_last[0] = 0;\n  c->enc_last[1] = 0;\n"
                        "  c->enc_speed[0] = ASMC_R(ASMC_ENC_OMEGA0_0);\n  c->enc_speed[1] = ASMC_R(ASMC_ENC_OMEGA0_1);\n"
                        "  c->enc_started = 0;\n"
                        "  c->enc_ts = ASMC_R(-1.0);\n  c->enc_gain = ASMC_R(1.0);\n"
                      : "")
    << "}\n\n"
    << "/* The switching gain now (fixed laws: their gain) [m/s^2]. */\n"
    << "static inline void asmc_controller_gain(const asmc_controller *c, double k[2]) {\n"
    << "  (void)c;\n"
    << "  k[0] = (double)(" << ForChannel(code.gain, 0) << ");\n"
    << "  k[1] = (double)(" << ForChannel(code.gain, 1) << ");\n}\n\n"
    << "/* One control step.\n"
    << " * ts:   the control period [s] (the law's state advances by it)\n"
    << " * meas: x [m], y [m], phi [rad], omega1, omega2 [rad/s] (wheel 1 right), as read now\n"
    << " * ref:  the look-ahead point's reference yd1, yd2 [m], their rates [m/s], their accelerations "
       "[m/s^2]\n"
    << " * tau:  the wheel torques [N m] to hold until the next step"
    << (limited ? ", within the torque limit" : "") << " */\n"
    << "static inline void asmc_controller_step(asmc_controller *c, double ts_in, const double meas[5],\n"
    << "                                        const double ref[6], double tau[2]) {\n"
    << "  const asmc_real ts = (asmc_real)ts_in;\n"
    << "  const asmc_real px = (asmc_real)meas[0], py = (asmc_real)meas[1], phi = (asmc_real)meas[2];\n"
    << "  const asmc_real w0 = (asmc_real)meas[3], w1 = (asmc_real)meas[4];\n"
    << "  asmc_real sp, cp;\n"
    << "  asmc_sincos(phi, &sp, &cp);\n"
    << "  /* J, its rate times omega, and the point's position and velocity (eqs. 26-31) */\n"
    << "  const asmc_real j11 = ASMC_HALF_R * cp - ASMC_CD * sp, j12 = ASMC_HALF_R * cp + ASMC_CD * sp;\n"
    << "  const asmc_real j21 = ASMC_HALF_R * sp + ASMC_CD * cp, j22 = ASMC_HALF_R * sp - ASMC_CD * cp;\n"
    << "  const asmc_real yaw = ASMC_C * (w0 - w1), sum = w0 + w1;\n"
    << "  const asmc_real jdw0 = -ASMC_HALF_R * sp * yaw * sum - ASMC_D * cp * yaw * yaw;\n"
    << "  const asmc_real jdw1 = ASMC_HALF_R * cp * yaw * sum - ASMC_D * sp * yaw * yaw;\n"
    << "  const asmc_real jw0 = j11 * w0 + j12 * w1, jw1 = j21 * w0 + j22 * w1;\n"
    << "  const asmc_real e0 = px + ASMC_D * cp - (asmc_real)ref[0], e1 = py + ASMC_D * sp - "
       "(asmc_real)ref[1];\n"
    << "  const asmc_real ed0 = jw0 - (asmc_real)ref[2], ed1 = jw1 - (asmc_real)ref[3];\n"
    << "  const asmc_real s0 = ed0 + ASMC_LAMBDA_0 * e0, s1 = ed1 + ASMC_LAMBDA_1 * e1;\n"
    << "  const asmc_real u00 = -jdw0 + (asmc_real)ref[4] - ASMC_LAMBDA_0 * ed0;\n"
    << "  const asmc_real u01 = -jdw1 + (asmc_real)ref[5] - ASMC_LAMBDA_1 * ed1;\n"
    << "  /* the law's gain and switching term (eq. 35) */\n";
  for (int i = 0; i < 2; ++i) h << "  const asmc_real k" << i << " = " << ForChannel(code.gain, i) << ";\n";
  for (int i = 0; i < 2; ++i) h << "  const asmc_real sw" << i << " = " << SwitchingCode(m, i) << ";\n";
  for (int i = 0; i < 2; ++i) h << "  const asmc_real us" << i << " = " << ForChannel(code.term, i) << ";\n";
  h << "  /* tau = H0 J^-1 (u0 + us) + C0 (eq. 29) */\n"
    << "  const asmc_real u0 = u00 + us0, u1 = u01 + us1;\n"
    << "  const asmc_real inv_det = ASMC_INV_DET; /* 1 / det J = 1 / (-r c d), whatever phi */\n"
    << "  const asmc_real a0 = (j22 * u0 - j12 * u1) * inv_det, a1 = (-j21 * u0 + j11 * u1) * inv_det;\n"
    << "  asmc_real t0 = ASMC_H11 * a0 + ASMC_H12 * a1, t1 = ASMC_H12 * a0 + ASMC_H11 * a1;\n";
  if (m.nominal.mca != 0.0)
    h << "  {\n    const asmc_real v = ASMC_R_WHEEL * (w0 + w1) * ASMC_R(0.5), kk = ASMC_MCA * yaw;\n"
      << "    t0 = t0 + kk * (ASMC_C * v - ASMC_R_WHEEL * ASMC_R(0.5) * yaw);\n"
      << "    t1 = t1 + kk * (-ASMC_C * v - ASMC_R_WHEEL * ASMC_R(0.5) * yaw);\n  }\n";
  else
    h << "  (void)ASMC_MCA;\n";
  if (m.compensate)
    for (int i = 0; i < 2; ++i)
      h << "  t" << i << " = t" << i << " + (" << Lit(m.nominal.fv[i]) << " * w" << i << " + "
        << FrictionLevel(m.nominal, i) << " + " << Lit(m.nominal.offset[i]) << ");\n";
  if (!code.advance.empty()) {
    h << "  /* the law's state, one step of ts */\n";
    for (int i = 0; i < 2; ++i) h << ForChannel(code.advance, i);
  } else {
    h << "  (void)c;\n  (void)ts;\n";
  }
  if (limited)
    h << "  t0 = asmc_clamp(t0, -ASMC_TORQUE_LIMIT, ASMC_TORQUE_LIMIT);\n"
      << "  t1 = asmc_clamp(t1, -ASMC_TORQUE_LIMIT, ASMC_TORQUE_LIMIT);\n";
  h << "  tau[0] = (double)t0;\n  tau[1] = (double)t1;\n}\n\n";
  if (enc.Enabled()) {
    h << "/* One control step from the wheel encoders' counts, with the speed estimate the gain set\n"
      << " * was tuned and validated with (call it, not asmc_controller_step, when the drive gives counts).\n"
      << " * pose:   x [m], y [m], phi [rad], as read now\n"
      << " * counts: the two wheels' encoder counts now (wheel 1 right; " << enc.ticks
      << " a revolution, forward positive)\n"
      << " * ref, tau: as for asmc_controller_step */\n"
      << "static inline void asmc_controller_step_counts(asmc_controller *c, double ts_in, const double pose[3],\n"
      << "                                               const long counts[2], const double ref[6], double tau[2]) {\n"
      << "  const asmc_real ts = (asmc_real)ts_in;\n"
      << "  double meas[5];\n"
      << "  int i;\n"
      << (enc.bandwidth > 0.0 ? "  /* the filter's gain, computed again only when the period changes */\n"
                                "  if (ts != c->enc_ts) {\n"
                                "    c->enc_gain = -ASMC_EXPM1(ASMC_R(ASMC_ENC_RATE) * ts);\n"
                                "    c->enc_ts = ts;\n"
                                "  }\n"
                              : "  (void)c->enc_ts; /* no filter: the gain stays 1 */\n")
      << "  for (i = 0; i < 2; ++i) {\n"
      << "    if (c->enc_started) {\n"
      << "      const asmc_real raw = (asmc_real)(counts[i] - c->enc_last[i]) * ASMC_R(ASMC_ENC_TICK) / ts;\n"
      << "      c->enc_speed[i] = c->enc_speed[i] + c->enc_gain * (raw - c->enc_speed[i]);\n"
      << "    }\n"
      << "    c->enc_last[i] = counts[i];\n"
      << "  }\n"
      << "  c->enc_started = 1;\n"
      << "  meas[0] = pose[0];\n  meas[1] = pose[1];\n  meas[2] = pose[2];\n"
      << "  meas[3] = (double)c->enc_speed[0];\n  meas[4] = (double)c->enc_speed[1];\n"
      << "  asmc_controller_step(c, ts_in, meas, ref, tau);\n"
      << "}\n\n";
  } else {
    h << "/* No encoders in the conditions this set was tuned under: it was validated on speeds read\n"
      << " * directly, so there is no asmc_controller_step_counts; feed asmc_controller_step the drive's\n"
      << " * own speed estimate. */\n\n";
  }
  h << "#endif /* ASMC_CONTROLLER_H */\n";
  return h.str();
}

const char* const kReplayProgram =
    R"(/* asmc_replay.c: replays asmc_replay.csv (a simulator run under the gain file's
 * conditions: what the controller read, its reference and the torque it
 * commanded, one row per control step) through asmc_controller.h, and
 * prints the largest torque difference. Exit 0 when it is within the
 * tolerance (default 1e-9 N m), 1 when not, 2 when the file is bad.
 * asmc_replay_counts.csv (a set tuned with encoders) holds the encoder
 * counts instead of the speeds, and replays through
 * asmc_controller_step_counts.
 *   cc -std=c99 -O2 asmc_replay.c -lm -o replay && ./replay asmc_replay.csv [TOLERANCE]
 *   ./replay asmc_replay_counts.csv [TOLERANCE]
 *   cc -std=c99 -O2 -DASMC_REAL=float asmc_replay.c -lm -o replay_f && ./replay_f asmc_replay.csv 1
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "asmc_controller.h"

int main(int argc, char **argv) {
  FILE *in;
  char header[512];
  double row[15], worst = 0.0, worst_t = 0.0, tolerance = 1e-9;
  long rows = 0, over = 0;
  int counts;
  asmc_controller c;
  if (argc < 2) {
    fprintf(stderr, "usage: %s asmc_replay.csv [TOLERANCE]\n", argv[0]);
    return 2;
  }
  if (argc > 2) tolerance = atof(argv[2]);
  in = fopen(argv[1], "r");
  if (!in || !fgets(header, sizeof header, in)) {
    fprintf(stderr, "%s: cannot read\n", argv[1]);
    return 2;
  }
  counts = strstr(header, "count1") != NULL;
#ifndef ASMC_ENC_TICKS
  if (counts) {
    fprintf(stderr, "%s: encoder counts, but this controller has no encoders\n", argv[1]);
    return 2;
  }
#endif
  asmc_controller_init(&c);
  for (;;) {
    double tau[2];
    int k, got = 0;
    for (k = 0; k < 15; ++k) got += fscanf(in, k ? ",%lf" : "%lf", &row[k]);
    if (got != 15) break;
    /* t, ts, x, y, phi, omega1, omega2 (or count1, count2), yd1, yd2, yd1_dot, yd2_dot, yd1_ddot,
     * yd2_ddot, tau1, tau2 */
#ifdef ASMC_ENC_TICKS
    if (counts) {
      const long n[2] = {(long)row[5], (long)row[6]};
      asmc_controller_step_counts(&c, row[1], &row[2], n, &row[7], tau);
    } else
#endif
      asmc_controller_step(&c, row[1], &row[2], &row[7], tau);
    for (k = 0; k < 2; ++k) {
      const double d = fabs(tau[k] - row[13 + k]);
      if (!(d <= worst)) {
        worst = d;
        worst_t = row[0];
      }
    }
    if (!(fabs(tau[0] - row[13]) <= tolerance && fabs(tau[1] - row[14]) <= tolerance)) ++over;
    ++rows;
  }
  fclose(in);
  if (rows == 0) {
    fprintf(stderr, "%s: no rows\n", argv[1]);
    return 2;
  }
  printf("%ld steps, largest torque difference %.3g N m at t = %.4g s, %ld steps beyond the tolerance %.3g N m\n",
         rows, worst, worst_t, over, tolerance);
  return worst <= tolerance ? 0 : 1;
}
)";

namespace {

std::string ReplayRows(const Scenario& sc, double duration, bool counts) {
  Scenario run = sc;
  run.simulation.duration = duration;
  // The counts' replay starts from the counts alone: noise on the speed
  // reading, which an encoder does not have, is left out.
  if (counts) run.simulation.noise.wheel_speed = 0.0;
  // The drive's rate limit and lag act after the command, on the robot's
  // side: the replay run keeps them ideal, so that the logged torque is the
  // command (limited, and delayed by whole samples, which the rows undo).
  run.simulation.actuator = ActuatorOptions{};
  if (Problem p = run.simulation.Validate())
    throw std::invalid_argument("the replay run's simulation." + p.Text());
  std::vector<LogRow> log;
  const RunResult result = RunScenario(run, nullptr, 0, &log);
  if (result.metrics.diverged)
    throw std::invalid_argument("the gain set's closed loop diverges in the replay run (" +
                                result.metrics.divergence_reason + "); nothing to export against");
  const auto trajectory = MakeTrajectory(run.trajectory);
  const double ts = run.simulation.control_period;
  std::string out = std::string("t,ts,x,y,phi,") + (counts ? "count1,count2" : "omega1,omega2") +
                    ",yd1,yd2,yd1_dot,yd2_dot,yd1_ddot,yd2_ddot,tau1,tau2\n";
  const double tick = counts ? 2.0 * std::numbers::pi / run.simulation.encoder.ticks : 1.0;
  out.reserve(log.size() * 300);
  // With the drive's delay of d samples, row n applies the command of row n - d.
  const auto shift = static_cast<std::size_t>(run.simulation.delay);
  char line[512];
  for (std::size_t n = 0; n + shift < log.size(); ++n) {
    const LogRow& r = log[n];
    const double t = r[0];
    const ReferencePoint ref = trajectory->Eval(t);
    std::snprintf(
        line, sizeof line,
        "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, ts,
        r[1], r[2], r[3], counts ? std::round(r[4] / tick) : r[6], counts ? std::round(r[5] / tick) : r[7],
        ref.p[0], ref.p[1], ref.v[0], ref.v[1], ref.a[0], ref.a[1], log[n + shift][8], log[n + shift][9]);
    out += line;
  }
  return out;
}

}  // namespace

std::string ReplayCsv(const Scenario& sc, double duration) { return ReplayRows(sc, duration, false); }

std::string ReplayCountsCsv(const Scenario& sc, double duration) {
  return sc.simulation.encoder.Enabled() ? ReplayRows(sc, duration, true) : std::string();
}

}  // namespace asmc::deploy
