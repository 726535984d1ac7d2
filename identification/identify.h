#pragma once
/// Identification of friction and inertia from wheel logs with Ceres:
/// equation error (fast, linear but for the smoothed Coulomb term), output
/// error by multiple shooting (started from the equation-error estimate),
/// identifiability from the singular values of the normalised Jacobian, and
/// the covariance of the estimate when the problem has full rank.

#include <Eigen/Dense>
#include <array>
#include <limits>
#include <utility>
#include <string>
#include <vector>

#include "core/named.h"
#include "identification/differentiator.h"
#include "identification/parameters.h"

namespace asmc::ident {

/// One uniformly sampled log, SI units (rad/s, N m).
struct WheelLog {
  std::string name;
  double dt = 0.0;
  std::vector<double> t;
  std::vector<double> omega[2];
  std::vector<double> tau[2];
  std::size_t size() const { return t.size(); }
  /// The samples [begin, end) as a log of their own.
  WheelLog Slice(std::size_t begin, std::size_t end) const;
};

/// kPredictionError: equation error, then the h-step-ahead prediction
/// error (IdentOptions::prediction_horizon) from its estimate.
enum class Method { kEquationError, kOutputError, kBoth, kPredictionError };
enum class Loss { kNone, kHuber, kCauchy };
/// The names params.json records; the command line's aliases are in
/// cli/cmd_identify.cc.
inline constexpr std::array<Named<Method>, 4> kMethodNames = {
    {{"equation-error", Method::kEquationError},
     {"output-error", Method::kOutputError},
     {"equation-error+output-error", Method::kBoth},
     {"equation-error+prediction-error", Method::kPredictionError}}};
inline constexpr std::array<Named<Loss>, 3> kLossNames = {
    {{"none", Loss::kNone}, {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}}};
const char* ToString(Method m);
const char* ToString(Loss l);

/// Per log, the speeds at the start of each output-error shooting segment.
using SegmentStates = std::vector<std::vector<std::array<double, 2>>>;

/// A start of the caller's own (IdentOptions::starts).
struct GivenStart {
  std::string name;
  std::array<double, kParamCount> theta{};
  /// The segment start speeds with it, one list per log (Minimum::states of
  /// another fit): a minimum is then resumed whole, its nuisance states
  /// included. Empty, or a list that does not match a log's segments: that
  /// log's segments start from its measured speeds.
  SegmentStates states;
};

struct IdentOptions {
  Parametrisation mode = Parametrisation::kBase;
  std::array<ParamSpec, kParamCount> params;  ///< see DefaultParams
  double r = 0.1, b = 0.15;                   ///< known geometry [m]
  double coulomb_width = 0.01;                ///< tanh smoothing of Coulomb friction in the fit [rad/s]
  Method method = Method::kBoth;
  DifferentiatorOptions differentiator;  ///< equation error's omega_dot
  double segment_length = 2.0;           ///< output error: shooting segment [s] (at least 10 samples, else an error)
  /// kPredictionError: the horizon h [samples]; each segment of h samples
  /// starts from the measured speeds (ignored by the other methods).
  int prediction_horizon = 10;
  int substeps = 0;  ///< output error: least RK4 steps per sample (0 = 1); more as stability needs
  double continuity_weight = 1.0;  ///< output error: weight of segment-end continuity
  /// Output error: extra starts beyond the equation-error one, space-filling
  /// (Halton) inside the bounds, log-uniform over 0.3x..3x of each free
  /// parameter's start where the bounds are wider; the lowest cost wins.
  int extra_starts = 0;
  /// Output error: starts of the caller's own beside those (each clamped
  /// to the bounds, the fixed parameters at their values): another fit's
  /// minima, say. Named in IdentResult::minima by their names.
  std::vector<GivenStart> starts;
  /// Free parameters that extend a smaller model (a parameter freed that
  /// is usually fixed): the smaller model, with these fixed at their start
  /// values, is fitted first with the same starts, and its optimum is one
  /// more start of this fit, so the larger model never fits worse than the
  /// nested one (IdentResult::nested_cost).
  std::vector<int> nested_fixed;
  /// Minima whose cost is within this fraction of the best are compared
  /// with it in standard errors.
  double minima_cost_tolerance = 0.05;
  Loss loss = Loss::kNone;
  double loss_scale = 1.0;       ///< in residual units (N m for equation error, rad/s for output error)
  double rank_tolerance = 1e-7;  ///< relative singular value below which a direction is unidentifiable
  int max_iterations = 200;
  /// Ceres's relative cost-change tolerance: the fit stops when an iteration
  /// lowers the cost by less than this fraction.
  double function_tolerance = 1e-14;
  int threads = 1;
  /// Output-error starts fitted at once (0: all cores); the result is the
  /// same for any number.
  int start_threads = 0;
  std::string Validate() const;
};

/// Start values, fixed flags and bounds for a platform: in the base
/// parametrisation h11, h12 and the friction are free, m_c a and the offsets
/// fixed (at the platform's values); in the physical one m_c, I_zzc and
/// the friction are free, the rest fixed. Friction >= 0, masses > 0.
std::array<ParamSpec, kParamCount> DefaultParams(const PlatformParams& start, Parametrisation mode);

/// The problem is not excited: these parameters cannot be determined.
class NotExcitedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The solver could not fit the model (for example, its simulation diverges
/// from the start point); the message says what to change.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// RK4 steps per sample that keep the explicit integration of the wheel
/// model stable: dt * lambda_max / 2, with lambda_max the largest rate of
/// H^-1 dtau_f/domega (Coulomb slope F_s / coulomb_width at rest), at least
/// 1 and at most 500.
int StableSubsteps(const std::array<double, kParamCount>& theta, Parametrisation mode, double r, double b,
                   double coulomb_width, double dt);

/// One output-error minimum of a multi-start fit.
struct Minimum {
  std::string start;  ///< "equation error" or "space-filling k"
  double cost = 0.0;  ///< Ceres' final cost (half the weighted sum of squares)
  std::array<double, kParamCount> theta{};
  bool failed = false;  ///< the solve from this start failed; `start` says why
  double max_se_distance = 0.0;  ///< largest |theta - best| / SE over the free parameters
  SegmentStates states;          ///< multiple shooting: the segment start speeds at the minimum, per log
};

struct IdentResult {
  Method method = Method::kBoth;
  Parametrisation mode = Parametrisation::kBase;
  std::array<double, kParamCount> theta{};
  std::vector<int> free;                ///< indices of the free parameters
  std::vector<double> singular_values;  ///< normalised reduced Jacobian, descending
  double condition_number = 0.0;
  bool rank_deficient = false;
  std::vector<std::string> notes;  ///< identifiability notes, one sentence each
  bool has_covariance = false;
  Eigen::MatrixXd covariance;     ///< free x free
  std::vector<double> std_error;  ///< per free parameter
  Eigen::MatrixXd correlation;
  double sigma = 0.0;  ///< residual standard deviation (N m or rad/s)
  double residual_rms = 0.0;
  long data_residuals = 0;
  int iterations = 0;
  int substeps = 1;  ///< RK4 steps per sample the output error used
  double solve_time_s = 0.0;
  std::string solver_report;
  /// The equation-error estimate (the start of output error with kBoth).
  std::array<double, kParamCount> ee_theta{};
  double ee_time_s = 0.0;
  double ee_sigma = 0.0;
  /// Output error: every start's minimum, the best first; distinct ones
  /// (differing by over 1e-3 relative) counted in `distinct_minima`.
  std::vector<Minimum> minima;
  int distinct_minima = 0;
  /// With nested_fixed: the best cost of the nested model (NaN: not fitted,
  /// or its fit failed, with why in `notes`).
  double nested_cost = std::numeric_limits<double>::quiet_NaN();
};

/// Fits the logs. Throws std::invalid_argument on bad options or too few
/// samples, NotExcitedError when the data cannot determine some base
/// parameter. A rank deficiency of the physical parametrisation (more free
/// inertias than the data can tell apart) is reported, not thrown.
IdentResult Identify(const std::vector<WheelLog>& logs, const IdentOptions& options);

/// Compares the minima of `result` (the best first) with the best: counts
/// the distinct ones, sets each one's distance from the best in the best's
/// standard errors, and adds a note for each minimum within
/// `minima_cost_tolerance` of the best cost that lies more than 2 standard
/// errors away (the data do not pick between them). Identify calls it.
void CompareMinima(const IdentOptions& options, IdentResult& result);

/// Simulation of the wheel speeds from the logged torques and its agreement
/// with the measurement: a free run from the first measured speed, or, with
/// a horizon > 0, restarted from the measured speed every `horizon` seconds
/// (the prediction a multiple-shooting fit is judged on).
struct FitReport {
  std::vector<double> simulated[2];
  double nrmse[2] = {0, 0};        ///< ||y - y_sim|| / ||y - mean(y)||
  double fit_percent[2] = {0, 0};  ///< 100 (1 - nrmse)
  double rms_error[2] = {0, 0};    ///< [rad/s]
  bool diverged = false;           ///< the free run blew up (metrics infinite)
  /// With a horizon: the fit of holding the measured speed at each restart
  /// (the persistence baseline a model must beat to add anything).
  double persistence_fit_percent[2] = {0, 0};
};
FitReport SimulateFit(const WheelLog& log, const std::array<double, kParamCount>& theta, Parametrisation mode,
                      double r, double b, double coulomb_width, int substeps, double horizon = 0.0);

}  // namespace asmc::ident
