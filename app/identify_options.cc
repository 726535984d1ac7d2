// The identify job's options (app/identify.h), in asmc_app: the command
// line builds its flags from them without loading the identify module.

#include "app/identify.h"

namespace asmc::app {

std::vector<OptionRow> IdentifyOptions::Rows() {
  return {
      {"logs", "log files (CSV)", &logs, Path()},
      {"--config", "identification config YAML (docs/identification.md)", &config, Path()},
      {"--scenario", "scenario whose plant gives start values and geometry", &request.scenario, Path()},
      {"--set", "override a key of that scenario", &request.sets},
      {"--columns", "column map, e.g. t=time,tau1=curR,tau2=curL,omega1=velR,omega2=velL", &columns},
      {"--speed-unit", "unit of the speed columns: rad/s or m/s (surface speed)", Key{"speed_unit"}},
      {"--wheel-radius", "wheel radius [m] (geometry and m/s conversion; default: the scenario's)",
       Key{"wheel_radius"}},
      {"--half-track", "half the distance between the wheels [m] (default: the scenario's)", Key{"half_track"}},
      {"--current-to-torque", "torque columns hold motor current: KT:GEAR:ETA:BIAS", Key{"current_to_torque"}},
      {"--unsigned-current", "sign the torque by the direction of motion", Key{"unsigned_current", "true"}},
      {"--resample", "resample to this period [s] (0: only when stamps are uneven)", Key{"resample"}},
      {"--method",
       "equation error (ee), output error (oe), both (ee, then oe from it), or pe (ee, then the --horizon-step "
       "prediction error)",
       Key{"method"}},
      {"--horizon", "pe: the prediction horizon of the fit [samples]", Key{"prediction_horizon"}},
      {"--parametrisation", "base (entries of H) or physical (masses, inertias)", Key{"parametrisation"}},
      {"--fix", "NAME=VALUE[,...]: hold parameters at values", &fix},
      {"--free", "NAME[,...]: let parameters be fitted", &free},
      {"--bound", "NAME=LO:HI[,...]", &bound},
      {"--prior", "NAME=MEAN:SD[,...]: Gaussian priors", &prior},
      {"--offsets", "fit a constant torque offset per wheel", Key{"offsets", "true"}},
      {"--coulomb-width", "tanh smoothing of Coulomb friction in the fit [rad/s]", Key{"coulomb_width"}},
      {"--window", "differentiator window [samples, odd]", Key{"differentiator.window"}},
      {"--order", "differentiator polynomial order", Key{"differentiator.order"}},
      {"--segment", "output-error shooting segment [s] (at least 10 samples)", Key{"segment_length"}},
      {"--restart-every", "validation: restart the simulated run from the measured speed this often [s]",
       Key{"restart_every"}},
      {"--horizons", "k-step-ahead prediction horizons: seconds (0.1s,0.5s,1.5s) or samples (1,3,10)",
       Key{"horizons"}},
      {"--substeps", "RK4 steps per sample in output error (0: as the sample period needs)", Key{"substeps"}},
      {"--starts", "output error: extra space-filling starts beside the equation-error one", Key{"starts"}},
      {"--loss", "robust loss: none, huber:SCALE or cauchy:SCALE", Key{"loss"}},
      {"--holdout", "fraction at the end of each log held out for validation", Key{"holdout"}},
      {"--validate-on", "whole log files held out for validation, FILE[,FILE...] (instead of --holdout)",
       &validate_on, Path()},
      {"--spread", "logs (refit leaving out each training log, when there are two or more) or none",
       Key{"spread"}},
      {"--determined-threshold",
       "a parameter whose 0.3x..3x scaling moves the held-out k-step fit by less than this many points is not "
       "determined",
       Key{"determined_threshold"}},
      ThreadsRow(Key{"threads"})};
}

Problem IdentifyOptions::Validate() const {
  IdentifyOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (logs.empty() && tables.empty()) return Problem("identify", "give at least one log file");
  return {};
}

}  // namespace asmc::app
