#pragma once
/// What the data can tell about each estimate, beyond the local Ceres
/// standard error (which holds only inside the model, at the minimum found):
///  - leave-one-log-out: the fit is repeated without each training log in
///    turn (a single log: without each of kBlocks contiguous blocks), with
///    the full fit's starts and from every distinct minimum it found; the
///    jackknife standard error of those estimates says how far the estimate
///    moves with a change of data, and a refit outside the reported
///    interval makes the parameter "not determined";
///  - prediction sensitivity: each free parameter is scaled by 0.3x and 3x
///    and the k-step prediction on the held-out data is scored again; a
///    parameter that moves it by less than a threshold is not determined by
///    these data, whatever its standard error (every parameter, when the
///    estimate's own predictions diverge). The scan starts predictions at
///    about 2000 samples per log.

#include <array>
#include <string>
#include <vector>

#include "identification/identify.h"

namespace asmc::ident {

struct ParameterEvidence {
  int param = 0;
  double local_se = 0.0;              ///< Ceres, at the minimum (0 without a covariance)
  std::vector<double> fold_estimates; ///< one per leave-one-log-out refit that succeeded
  double spread_se = 0.0;             ///< jackknife standard error of the folds (0 with < 2)
  /// The wider of the local error and the spread's, the spread's scaled by
  /// SpreadScale (its interval is Student's t with folds - 1 degrees of
  /// freedom), so that 1.96 used_se is the 95 % half-width either way.
  double used_se = 0.0;
  bool widened = false;               ///< the spread is the wider
  std::array<double, 2> scaled_fit{};  ///< pooled k-step fit % at 0.3x and 3x (or 0.3 and 3 times the start at 0)
  double fit_change = 0.0;  ///< largest |change| of that fit from the estimate's [points]; NaN: not assessed
  /// Refits whose estimate lies outside value +- 1.96 times the wider of
  /// the local and the spread's standard error. The interval is then
  /// widened to hold every refit (used_se = the largest |refit - value| /
  /// 1.96), so that it is no narrower than the data's own disagreement.
  int folds_outside = 0;
  bool held_refits = false;  ///< used_se was widened so
  /// The largest |refit - value| / |value| (0 without refits).
  double refit_disagreement = 0.0;
  /// fit_change >= the threshold (true when not assessed), and no refit
  /// further than kRefitTolerance of the value from it.
  bool determined = true;
};

/// A refit further from the estimate than this share of its value: the
/// data leave the parameter open (not determined), whatever its interval.
inline constexpr double kRefitTolerance = 0.10;

/// t_{0.975, n-1} / 1.96: how much wider a 95 % interval from the spread of
/// n refits is than a normal one with the same standard error (1.62 for
/// the 4 blocks of one log; 1 for n < 2, where there is no spread).
double SpreadScale(std::size_t n);

/// Blocks a single training log is cut into for its jackknife.
inline constexpr std::size_t kBlocks = 4;

struct EvidenceOptions {
  bool leave_one_out = true;                ///< needs two or more logs
  std::array<double, 2> scales = {0.3, 3.0};
  double threshold_points = 1.0;            ///< of pooled k-step fit %, at the longest horizon
  int threads = 0;                          ///< refits at once (0: all cores); the result is the same for any
};

struct Evidence {
  std::vector<ParameterEvidence> params;  ///< per free parameter, in IdentResult::free order
  int folds = 0;                          ///< leave-one-log-out refits attempted (0: not run)
  bool blocks = false;                    ///< one training log: the folds leave out blocks of it
  std::vector<std::string> fold_notes;    ///< refits that failed, and why
  int horizon = 0;                        ///< samples of the sensitivity's prediction
  double base_fit = 0.0;                  ///< pooled k-step fit % of the estimate at that horizon
  bool diverged = false;                  ///< the estimate's predictions diverge: nothing is determined
  double threshold_points = 1.0;
  std::array<double, 2> scales = {0.3, 3.0};
};

/// Runs both checks. `scored` are the logs the prediction is scored on (the
/// held-out logs, or the training logs when none is held out); `start` the
/// start values (the scale of a parameter estimated at 0).
Evidence AssessEvidence(const std::vector<WheelLog>& fit_logs, const std::vector<WheelLog>& scored,
                        const IdentOptions& options, const IdentResult& result, int substeps, int horizon,
                        const EvidenceOptions& evidence_options);

/// The result with the used standard errors: each free parameter's SE and
/// its rows and columns of the covariance scaled from the local to the used
/// one (the correlations stay).
void UseWiderErrors(const Evidence& evidence, IdentResult& result);

}  // namespace asmc::ident
