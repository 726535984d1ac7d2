#include "cli/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "cli/errors.h"
#include "cli/plot.h"
#include "core/format.h"

namespace asmc::app {

namespace {

using nlohmann::json;

std::string Num(const json& v, int digits = 4) {
  if (v.is_number()) return FormatNumber(v.get<double>(), digits);
  if (v.is_array()) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : ", ") + Num(e, digits);
    return out;
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_object()) {
    std::string out;
    for (const auto& [k, e] : v.items()) out += (out.empty() ? "" : ", ") + k + " " + Num(e, digits);
    return out;
  }
  return v.is_null() ? "-" : v.dump();
}

/// Axis ticks: about five round values over [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  const double span = hi - lo;
  if (!(span > 0.0)) return {lo};
  const double raw = span / 5.0, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2.0 * mag : raw / mag < 7.5 ? 5.0 * mag : 10.0 * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

class Page {
 public:
  void Heading(int level, const std::string& text) {
    os_ << "<h" << level << ">" << HtmlEscape(text) << "</h" << level << ">\n";
  }
  void Paragraph(const std::string& text) { os_ << "<p>" << HtmlEscape(text) << "</p>\n"; }
  void List(const std::vector<std::string>& items) {
    if (items.empty()) return;
    os_ << "<ul>\n";
    for (const auto& i : items) os_ << "<li>" << HtmlEscape(i) << "</li>\n";
    os_ << "</ul>\n";
  }
  void Table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
             const std::vector<bool>& marked = {}) {
    os_ << "<table>\n<tr>";
    for (const auto& h : header) os_ << "<th>" << HtmlEscape(h) << "</th>";
    os_ << "</tr>\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      os_ << (r < marked.size() && marked[r] ? "<tr class=\"mark\">" : "<tr>");
      for (const auto& c : rows[r]) os_ << "<td>" << HtmlEscape(c) << "</td>";
      os_ << "</tr>\n";
    }
    os_ << "</table>\n";
  }
  void Raw(const std::string& html) { os_ << html << "\n"; }
  std::string Text() const { return os_.str(); }

 private:
  std::ostringstream os_;
};

void GainSection(Page& page, const ReportInputs& in) {
  const json& g = in.gains;
  page.Heading(2, "Gain set: " + g.value("controller_type", std::string("?")) + " on " + g.value("scenario", std::string("?")));
  if (!in.gains_path.empty()) page.Paragraph("File: " + in.gains_path + " (" + g.value("version", std::string()) + ")");
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> marked;
  const json variables = g.value("variables", json::array());
  for (const auto& v : variables) {
    const std::string bound = v.value("at_bound", std::string("none"));
    rows.push_back({v.value("name", std::string()), Num(v["value"], 5), v.value("unit", std::string()),
                    Num(v.value("range", json()), 4), v.value("fixed", false) ? "fixed" : (bound == "none" ? "" : "at its " + bound + " bound")});
    marked.push_back(bound != "none" && !v.value("fixed", false));
  }
  page.Table({"variable", "value", "unit", "search range", "note"}, rows, marked);
  const json& o = g.value("objective", json::object());
  std::ostringstream obj;
  obj << "Objective " << Num(o.value("value", json())) << " (" << o.value("spec", std::string()) << ")";
  if (o.contains("start_value")) obj << ", from " << Num(o["start_value"]) << " at the start point";
  obj << "; " << Num(g.value("tuning_members_failing", json())) << " of " << Num(g["ensemble"].value("members", json()))
      << " tuning members fail; " << Num(g.value("evaluations", json())) << " evaluations in "
      << Num(g.value("wall_time_s", json()), 3) << " s, seed " << Num(g.value("seed", json())) << ".";
  page.Paragraph(obj.str());
  const json& c = g.value("conditions", json::object());
  if (c.contains("tuned_with")) page.Paragraph("Conditions: " + Num(c["tuned_with"]));
  if (c.contains("criteria")) page.Paragraph("A member fails above: " + Num(c["criteria"]) + ".");
  page.Heading(3, "Findings");
  std::vector<std::string> findings;
  const json listed = g.value("findings", json::array());
  for (const auto& f : listed) findings.push_back(f.get<std::string>());
  page.List(findings);
  if (g.contains("recommendation")) {
    const json& rec = g["recommendation"];
    page.Heading(3, "The laws compared on the same members");
    std::vector<std::vector<std::string>> laws;
    std::vector<bool> chosen;
    for (const auto& l : rec["candidates"]) {
      laws.push_back({l.value("law", std::string()), Num(l.contains("objective") ? l["objective"].value("value", json()) : json()),
                      Num(l.value("mean_tail_rms_error", json())), Num(l.value("evaluations", json())),
                      l.contains("started_from") ? "also from the " + l["started_from"].value("law", std::string()) + " optimum" : ""});
      chosen.push_back(l.value("law", std::string()) == rec.value("law", std::string()));
    }
    page.Table({"law", "objective", "mean tail RMS [m]", "evaluations", "start"}, laws, chosen);
    page.Paragraph("Recommended: " + rec.value("reason", std::string()));
  }
  if (g.contains("nested") && g["nested"].is_object())
    page.Paragraph("Nested: " + g["nested"].value("law", std::string()) + " tuned first, objective " +
                   Num(g["nested"].value("value", json())) + "; " + g["nested"].value("note", std::string()));
  if (!in.trace.empty()) {
    std::map<int, ChartSeries> best;
    for (const auto& r : in.trace) {
      auto& s = best[static_cast<int>(r[1])];
      s.name = "search " + std::to_string(static_cast<int>(r[1])) + ": best so far";
      s.x.push_back(r[0]);
      s.y.push_back(r[6]);
    }
    std::vector<ChartSeries> series;
    for (auto& [job, s] : best) series.push_back(std::move(s));
    page.Raw(SvgLineChart("Convergence of the search", series, "evaluation", "objective (log)", true));
  }
}

void ValidationSection(Page& page, const json& v) {
  page.Heading(2, "Validation on " + Num(v["gains"].value("members", json())) + " held-out members");
  page.Paragraph(v.value("conditions", std::string()));
  std::vector<const json*> sets = {&v["gains"]};
  if (v.contains("baselines") && v["baselines"].is_array())
    for (const auto& b : v["baselines"]) sets.push_back(&b);
  std::vector<std::string> header = {"metric", "unit"};
  for (const json* s : sets) header.push_back(s->value("label", std::string()));
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> objective = {"objective", "-"};
  for (const json* s : sets) objective.push_back(Num((*s)["objective"].value("value", json())));
  rows.push_back(objective);
  for (const auto& [metric, stats] : v["gains"]["metrics"].items()) {
    std::vector<std::string> row = {metric + " (mean)", stats.value("unit", std::string())};
    for (const json* s : sets)
      row.push_back((*s)["metrics"].contains(metric) ? Num((*s)["metrics"][metric].value("mean", json())) : "-");
    rows.push_back(row);
  }
  std::vector<std::string> fails = {"failing members", "-"}, worst = {"worst member's share of a limit", "-"};
  for (const json* s : sets) {
    fails.push_back(Num(s->value("failures", json())) + " of " + Num(s->value("members", json())));
    worst.push_back(Num(s->value("worst_margin", json())));
  }
  rows.push_back(fails);
  rows.push_back(worst);
  page.Table(header, rows);
  page.Paragraph(v["gains"].value("statement", std::string()));
  // The distributions: median, 90th percentile and worst member of each set.
  std::ostringstream figs;
  for (const char* metric : {"tail_rms", "torque_rms", "chattering", "convergence"}) {
    if (!v["gains"]["metrics"].contains(metric)) continue;
    std::vector<ChartSeries> series;
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const json& st = (*sets[k])["metrics"].value(metric, json::object());
      ChartSeries s;
      s.name = (*sets[k]).value("label", std::string());
      s.points = false;
      const double q[] = {0.5, 0.9, 1.0};
      const char* key[] = {"median", "p90", "worst"};
      for (int i = 0; i < 3; ++i)
        if (st.contains(key[i]) && st[key[i]].is_number()) s.x.push_back(q[i]), s.y.push_back(st[key[i]].get<double>());
      series.push_back(s);
    }
    figs << SvgLineChart(std::string(metric) + ": median, 90th percentile and worst member", series,
                         "quantile of the held-out members", metric + std::string(" [") +
                             v["gains"]["metrics"][metric].value("unit", std::string()) + "]",
                         true);
  }
  page.Raw("<div class=\"figs\">" + figs.str() + "</div>");
}

void StressSection(Page& page, const json& s) {
  page.Heading(2, "Worst case found by stress");
  const json& w = s.value("worst", json::object());
  page.Paragraph("Worst cost " + Num(w.value("cost", json())) + " (" + Num(s.value("target", json())) + "), " +
                 Num(s.value("ratio_to_sampled_worst", json())) + " times the worst of " +
                 Num(s["sampled"].value("members", json())) + " sampled members; it " +
                 (w.value("fails", false) ? "fails" : "does not fail") + " the criteria, share of a limit " +
                 Num(w.value("margin", json())) + ".");
  std::vector<std::vector<std::string>> rows;
  const json plant = w.value("plant", json::object());
  for (const auto& [k, val] : plant.items()) rows.push_back({k, Num(val, 5)});
  rows.push_back({"control_period", Num(w.value("control_period", json()), 5)});
  rows.push_back({"noise_seed", Num(w.value("noise_seed", json()))});
  page.Table({"worst member", "value"}, rows);
  if (w.contains("why")) page.Paragraph(Num(w["why"]));
}

void ParamsSection(Page& page, const json& p) {
  page.Heading(2, "Identification: " + p.value("method", std::string()));
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> marked;
  const json parameters = p.value("parameters", json::object());
  for (const auto& [name, e] : parameters.items()) {
    if (!e.value("used", true)) continue;
    const bool free = e.value("free", false);
    const bool determined = e.value("determined", true);
    rows.push_back({name, Num(e.value("value", json()), 5), free ? Num(e.value("std_error", json()), 3) : "fixed",
                    free ? "[" + Num(e.value("ci95", json()), 4) + "]" : "", e.value("unit", std::string()),
                    !free ? "" : (determined ? "determined" : "not determined")});
    marked.push_back(free && !determined);
  }
  page.Table({"parameter", "value", "standard error", "95 % interval", "unit", "by these data"}, rows, marked);
  page.Paragraph("A parameter is not determined when the data cannot tell its value: its interval is wide, its "
                 "leave-one-log-out refits disagree, or scaling it moves the prediction little (docs/identification.md).");
  // The fits: each held-out log run free and restarted from the measured
  // speeds every horizon, against holding the last speed (per wheel).
  const json held = p.value("validation", json::object()).value("logs", json::array());
  if (!held.empty()) {
    std::vector<std::vector<std::string>> fits;
    for (const auto& log : held) {
      const json free_run = log.value("free_run", json::object()), restarted = log.value("restarted_every_horizon", json::object());
      fits.push_back({log.value("log", std::string()), Num(free_run.value("fit_percent", json()), 3),
                      Num(restarted.value("fit_percent", json()), 3), Num(log.value("persistence_baseline_fit_percent", json()), 3),
                      Num(log.value("horizon_s", json()))});
    }
    page.Table({"held-out log", "free-run fit [%] (wheel 1, 2)", "restarted every horizon [%]", "holding the last speed [%]",
                "horizon [s]"},
               fits);
  }
  const json& pred = p.value("prediction", json::object());
  std::map<double, std::pair<double, int>> model, hold;
  const json logs = pred.value("logs", json::array());
  for (const auto& log : logs) {
    const json horizons = log.value("horizons", json::array());
    for (const auto& h : horizons) {
      if (!h.contains("fit_percent") || !h["fit_percent"].is_number()) continue;
      const double k = h.value("samples", 0.0);
      model[k].first += h["fit_percent"].get<double>(), ++model[k].second;
      if (h.contains("persistence_fit_percent") && h["persistence_fit_percent"].is_number())
        hold[k].first += h["persistence_fit_percent"].get<double>(), ++hold[k].second;
    }
  }
  if (!model.empty()) {
    ChartSeries m{"the identified model", {}, {}, false}, h{"holding the last speed", {}, {}, false};
    for (const auto& [k, s] : model) m.x.push_back(k), m.y.push_back(s.first / s.second);
    for (const auto& [k, s] : hold) h.x.push_back(k), h.y.push_back(s.first / s.second);
    page.Raw(SvgLineChart("Prediction fit on the " + pred.value("data", std::string("held-out")) + " logs (mean over logs)",
                          {m, h}, "samples ahead", "fit [%]", false));
  }
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string SvgLineChart(const std::string& title, const std::vector<ChartSeries>& series, const std::string& x_label,
                         const std::string& y_label, bool log_y) {
  const double W = 760, H = 320, L = 70, R = 230, T = 30, B = 45;
  auto fy = [log_y](double y) { return log_y ? std::log10(y) : y; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (log_y && !(s.y[i] > 0.0))) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, fy(s.y[i])), y1 = std::max(y1, fy(s.y[i]));
    }
  std::ostringstream os;
  os << "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 "
     << W << " " << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  os << "<text x=\"" << L << "\" y=\"18\" font-size=\"14\">" << HtmlEscape(title) << "</text>\n";
  if (!(x1 >= x0) || !(y1 >= y0)) {
    os << "<text x=\"" << L << "\" y=\"" << H / 2 << "\">no finite values to draw</text></svg></figure>";
    return os.str();
  }
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  if (y1 == y0) y0 -= log_y ? 0.5 : 0.5 * std::max(1e-12, std::abs(y0)), y1 += log_y ? 0.5 : 0.5 * std::max(1e-12, std::abs(y1));
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
  os << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\"" << H - T - B
     << "\" fill=\"none\" stroke=\"#444\"/>\n";
  for (double t : Ticks(x0, x1))
    os << "<line x1=\"" << px(t) << "\" x2=\"" << px(t) << "\" y1=\"" << T << "\" y2=\"" << H - B
       << "\" stroke=\"#ddd\"/><text x=\"" << px(t) << "\" y=\"" << H - B + 15 << "\" text-anchor=\"middle\">"
       << FormatNumber(t, 4) << "</text>\n";
  std::vector<double> yt;
  if (log_y) {
    for (double d = std::ceil(y0); d <= y1; d += std::max(1.0, std::ceil((y1 - y0) / 6.0))) yt.push_back(d);
    if (yt.empty()) yt = Ticks(y0, y1);
  } else {
    yt = Ticks(y0, y1);
  }
  for (double t : yt)
    os << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << py(t) << "\" y2=\"" << py(t)
       << "\" stroke=\"#ddd\"/><text x=\"" << L - 5 << "\" y=\"" << py(t) + 4 << "\" text-anchor=\"end\">"
       << FormatNumber(log_y ? std::pow(10.0, t) : t, 4) << "</text>\n";
  os << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\">" << HtmlEscape(x_label)
     << "</text>\n<text transform=\"translate(14," << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
     << HtmlEscape(y_label) << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const char* colour = DistinctColour(k);
    std::ostringstream pts;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (log_y && !(s.y[i] > 0.0))) continue;
      if (s.points)
        os << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(fy(s.y[i])) << "\" r=\"2.5\" fill=\"" << colour << "\"/>";
      else
        pts << px(s.x[i]) << "," << py(fy(s.y[i])) << " ";
    }
    if (!s.points)
      os << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"" << pts.str() << "\"/>\n";
    const double ly = T + 14 + 18 * static_cast<double>(k);
    os << "<line x1=\"" << W - R + 10 << "\" x2=\"" << W - R + 30 << "\" y1=\"" << ly - 4 << "\" y2=\"" << ly - 4
       << "\" stroke=\"" << colour << "\" stroke-width=\"3\"/><text x=\"" << W - R + 35 << "\" y=\"" << ly << "\">"
       << HtmlEscape(s.name.size() > 34 ? s.name.substr(0, 33) + "…" : s.name) << "</text>\n";
  }
  os << "</svg></figure>";
  return os.str();
}

std::vector<std::vector<double>> ReadTraceRows(const std::string& path) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  if (!in) return rows;
  std::string line;
  std::getline(in, line);  // header
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (row.size() < 7 && std::getline(cells, cell, ',')) {
      double v = 0.0;
      if (!ParseNumber(cell, &v))
        throw InputError(path + ":" + std::to_string(n) + ": not a trace row (a number expected, got '" + cell + "')");
      row.push_back(v);
    }
    if (row.size() < 7) throw InputError(path + ":" + std::to_string(n) + ": a trace row has at least 7 columns");
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string ReportHtml(const ReportInputs& in) {
  Page page;
  std::string title = "asmc report";
  if (in.gains.is_object()) title += ": " + in.gains.value("controller_type", std::string()) + " on " + in.gains.value("scenario", std::string());
  else if (in.params.is_object()) title += ": identification";
  page.Heading(1, title);
  if (in.gains.is_object()) GainSection(page, in);
  if (in.validation.is_object()) ValidationSection(page, in.validation);
  if (in.stress.is_object()) StressSection(page, in.stress);
  if (in.params.is_object()) ParamsSection(page, in.params);
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + HtmlEscape(title) +
         "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}"
         "th{background:#eee}tr.mark td{background:#fff3cd}figure{margin:1em 0}</style></head>\n<body>\n" +
         page.Text() + "</body></html>\n";
}

}  // namespace asmc::app
