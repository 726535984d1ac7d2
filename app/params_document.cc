#include "app/params_document.h"

#include <algorithm>
#include <cmath>

namespace asmc::app {

namespace {

nlohmann::json FitMetrics(const ident::FitReport& f) {
  if (f.diverged) return {{"diverged", true}, {"nrmse", nullptr}, {"fit_percent", nullptr}};
  return {{"diverged", false},
          {"nrmse", {f.nrmse[0], f.nrmse[1]}},
          {"fit_percent", {f.fit_percent[0], f.fit_percent[1]}},
          {"rms_error_rad_s", {f.rms_error[0], f.rms_error[1]}}};
}

nlohmann::json Parameters(const ident::IdentResult& r, const ident::IdentOptions& o) {
  nlohmann::json params;
  for (int p = 0; p < ident::kParamCount; ++p) {
    nlohmann::json e = {{"value", r.theta[p]}, {"unit", ident::ParamUnit(p)}};
    const auto it = std::find(r.free.begin(), r.free.end(), p);
    e["free"] = it != r.free.end();
    e["used"] = ident::UsedBy(o.mode, p);
    if (o.params[p].has_prior) e["prior"] = {o.params[p].prior_mean, o.params[p].prior_sd};
    if (it != r.free.end() && r.has_covariance) {
      const double se = r.std_error[static_cast<std::size_t>(it - r.free.begin())];
      e["std_error"] = se;
      e["ci95"] = {r.theta[p] - 1.96 * se, r.theta[p] + 1.96 * se};
    }
    params[ident::kParamNames[p]] = e;
  }
  return params;
}

/// The entries of H from H_sum and H_diff, with standard errors when both are free.
nlohmann::json DerivedInertia(const ident::IdentResult& r) {
  const double S = r.theta[ident::kHsum], D = r.theta[ident::kHdiff];
  nlohmann::json derived = {{"h11", {{"value", 0.5 * (S + D)}}}, {"h12", {{"value", 0.5 * (S - D)}}}};
  const auto is = std::find(r.free.begin(), r.free.end(), ident::kHsum);
  const auto id = std::find(r.free.begin(), r.free.end(), ident::kHdiff);
  if (r.has_covariance && is != r.free.end() && id != r.free.end()) {
    const long a = is - r.free.begin(), b = id - r.free.begin();
    const double vs = r.covariance(a, a), vd = r.covariance(b, b), c = r.covariance(a, b);
    derived["h11"]["std_error"] = 0.5 * std::sqrt(std::max(0.0, vs + vd + 2 * c));
    derived["h12"]["std_error"] = 0.5 * std::sqrt(std::max(0.0, vs + vd - 2 * c));
  }
  return derived;
}

void Covariance(const ident::IdentResult& r, nlohmann::json& j) {
  if (!r.has_covariance) {
    j["covariance"] = nullptr;
    j["correlation"] = nullptr;
    return;
  }
  std::vector<std::string> names;
  for (int p : r.free) names.push_back(ident::kParamNames[p]);
  std::vector<std::vector<double>> cov(r.free.size()), cor(r.free.size());
  for (std::size_t a = 0; a < r.free.size(); ++a)
    for (std::size_t b = 0; b < r.free.size(); ++b) {
      cov[a].push_back(r.covariance(static_cast<long>(a), static_cast<long>(b)));
      cor[a].push_back(r.correlation(static_cast<long>(a), static_cast<long>(b)));
    }
  j["covariance"] = {{"names", names}, {"matrix", cov}};
  j["correlation"] = {{"names", names}, {"matrix", cor}};
}

}  // namespace

nlohmann::json FitToJson(const ident::FitReport& free_run, const ident::FitReport& restarted,
                         double horizon_s, const std::string& name, std::size_t samples) {
  return {{"log", name},
          {"samples", samples},
          {"free_run", FitMetrics(free_run)},
          {"horizon_s", horizon_s},
          {"restarted_every_horizon", FitMetrics(restarted)},
          {"persistence_baseline_fit_percent",
           {restarted.persistence_fit_percent[0], restarted.persistence_fit_percent[1]}}};
}

nlohmann::json ParamsDocument(const ident::IdentResult& r, const ident::IdentOptions& o,
                              const ParamsEvidence& ev) {
  nlohmann::json j;
  j["format"] = kParamsFormat;
  j["version"] = std::string("asmc ") + ASMC_VERSION;
  j["method"] = ToString(r.method);
  j["parametrisation"] = o.mode == ident::Parametrisation::kBase ? "base" : "physical";
  j["geometry"] = {{"r", o.r}, {"b", o.b}};
  if (!ev.limits.is_null()) j["limits"] = ev.limits;
  j["coulomb_width"] = o.coulomb_width;
  j["parameters"] = Parameters(r, o);
  if (o.mode == ident::Parametrisation::kBase) j["derived"] = DerivedInertia(r);
  Covariance(r, j);
  j["identifiability"] = {
      {"singular_values", r.singular_values},
      {"condition_number",
       std::isfinite(r.condition_number) ? nlohmann::json(r.condition_number) : nlohmann::json("inf")},
      {"rank_deficient", r.rank_deficient},
      {"notes", r.notes}};
  nlohmann::json ee;
  for (int p : r.free) ee[ident::kParamNames[p]] = r.ee_theta[p];
  j["fit"] = {{"sigma", r.sigma},
              {"sigma_unit", r.method == ident::Method::kEquationError ? "N m" : "rad/s"},
              {"residual_rms", r.residual_rms},
              {"residuals", r.data_residuals},
              {"iterations", r.iterations},
              {"solve_time_s", r.solve_time_s},
              {"equation_error_time_s", r.ee_time_s},
              {"equation_error_estimate", ee},
              {"solver", r.solver_report},
              {"loss", ToString(o.loss)},
              {"differentiator", {{"window", o.differentiator.window}, {"order", o.differentiator.order}}},
              {"segment_length_s", o.segment_length},
              {"prediction_horizon_samples",
               r.method == ident::Method::kPredictionError ? nlohmann::json(o.prediction_horizon) : nullptr},
              {"substeps", ev.substeps},
              {"training", ev.training}};
  j["validation"] = {{"held_out", ev.held_out}, {"logs", ev.validation}};
  if (!r.minima.empty()) {
    nlohmann::json minima = nlohmann::json::array();
    for (const auto& m : r.minima) {
      nlohmann::json e = {{"start", m.start}, {"failed", m.failed}};
      if (!m.failed) {
        e["cost"] = m.cost;
        e["std_errors_from_best"] = m.max_se_distance;
        for (int p : r.free) e["theta"][ident::kParamNames[p]] = m.theta[p];
      }
      minima.push_back(e);
    }
    j["fit"]["minima"] = {{"starts", r.minima.size()}, {"distinct", r.distinct_minima}, {"list", minima}};
  }
  if (!o.nested_fixed.empty()) {
    nlohmann::json fixed = nlohmann::json::array();
    for (int p : o.nested_fixed) fixed.push_back(ident::kParamNames[p]);
    j["fit"]["nested"] = {{"fixed_in_the_nested_model", fixed},
                          {"nested_cost", std::isfinite(r.nested_cost) ? nlohmann::json(r.nested_cost) : nullptr},
                          {"cost", r.minima.empty() || r.minima.front().failed ? nullptr
                                                                                 : nlohmann::json(r.minima.front().cost)}};
  }
  if (!ev.prediction.is_null()) j["prediction"] = ev.prediction;
  if (ev.parameter_evidence.is_object())
    for (const auto& [name, e] : ev.parameter_evidence.items())
      if (j["parameters"].contains(name)) j["parameters"][name].update(e);
  nlohmann::json files = nlohmann::json::array();
  for (const ident::WheelLog* log : ev.fit_logs)
    files.push_back({{"log", log->name}, {"samples", log->size()}, {"dt", log->dt}});
  j["data"] = {{"fit", files}, {"notes", ev.notes}};
  j["figures"] = ev.figures;
  return j;
}

}  // namespace asmc::app
