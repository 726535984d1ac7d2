#include "cli/report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "app/errors.h"
#include "cli/plot.h"
#include "core/format.h"
#include "core/plant_registry.h"

namespace asmc::app {

namespace {

using nlohmann::json;

/// A member of an object, or null: documents may lack any of them (a gain
/// file written by hand), and a page shows "-" for what is not there.
const json& Field(const json& j, const std::string& key) {
  static const json kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

// A law's mean tail RMS in a gain file's comparison; files written before
// the metric had one name call it `mean_tail_rms_error`.
const json& MeanTailRms(const json& j) {
  const json& v = Field(j, "mean_tail_rms");
  return v.is_null() ? Field(j, "mean_tail_rms_error") : v;
}

std::string Str(const json& j, const std::string& key) {
  const json& v = Field(j, key);
  return v.is_string() ? v.get<std::string>() : std::string();
}
bool Flag(const json& j, const std::string& key, bool otherwise = false) {
  const json& v = Field(j, key);
  return v.is_boolean() ? v.get<bool>() : otherwise;
}

std::string Num(const json& v, int digits = 4) {
  if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());  // a seed, a count: every digit
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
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
  page.Heading(2, "Gain set: " + Str(g, "controller_type") + " on " + Str(g, "scenario"));
  if (!in.gains_path.empty()) page.Paragraph("File: " + in.gains_path + " (" + Str(g, "version") + ")");
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> marked;
  const json variables = Field(g, "variables");
  for (const auto& v : variables) {
    const std::string bound = Str(v, "at_bound").empty() ? std::string("none") : Str(v, "at_bound");
    rows.push_back({Str(v, "name"), Num(Field(v, "value"), 5), Str(v, "unit"),
                    Num(Field(v, "range"), 4), Flag(v, "fixed") ? "fixed" : (bound == "none" ? "" : "at its " + bound + " bound")});
    marked.push_back(bound != "none" && !Flag(v, "fixed"));
  }
  page.Table({"variable", "value", "unit", "search range", "note"}, rows, marked);
  const json& o = Field(g, "objective");
  std::ostringstream obj;
  obj << "Objective " << Num(Field(o, "value")) << " (" << Str(o, "spec") << ")";
  if (o.contains("start_value")) obj << ", from " << Num(Field(o, "start_value")) << " at the start point";
  obj << "; " << Num(Field(g, "tuning_members_failing")) << " of " << Num(Field(Field(g, "ensemble"), "members"))
      << " tuning members fail; " << Num(Field(g, "evaluations")) << " evaluations in "
      << Num(Field(g, "wall_time_s"), 3) << " s, seed " << Num(Field(g, "seed")) << ".";
  page.Paragraph(obj.str());
  const json& c = Field(g, "conditions");
  if (c.contains("tuned_with")) page.Paragraph("Conditions: " + Num(Field(c, "tuned_with")));
  if (c.contains("criteria")) page.Paragraph("A member fails above: " + Num(Field(c, "criteria")) + ".");
  page.Heading(3, "Findings");
  std::vector<std::string> findings;
  const json listed = Field(g, "findings");
  for (const auto& f : listed) findings.push_back(f.is_string() ? f.get<std::string>() : Num(f));
  page.List(findings);
  if (g.contains("recommendation")) {
    const json& rec = Field(g, "recommendation");
    page.Heading(3, "The laws compared on the same members");
    std::vector<std::vector<std::string>> laws;
    std::vector<bool> chosen;
    for (const auto& l : Field(rec, "candidates")) {
      const bool held = l.contains("held_out");
      laws.push_back({Str(l, "law"), Num(Field(Field(l, "objective"), "value")),
                      held ? Num(Field(Field(l, "held_out"), "objective")) : "-",
                      Num(MeanTailRms(held ? Field(l, "held_out") : l)),
                      Num(Field(l, "evaluations")),
                      l.contains("started_from") ? "also from the " + Str(Field(l, "started_from"), "law") + " optimum" : ""});
      chosen.push_back(Str(l, "law") == Str(rec, "law"));
    }
    page.Table({"law", "objective (tuning)", "objective (held out)", "mean tail RMS [m]", "evaluations", "start"},
               laws, chosen);
    if (rec.contains("comparisons")) {
      std::vector<std::vector<std::string>> pairs;
      std::vector<bool> decisive;
      for (const auto& pair : Field(rec, "comparisons")) {
        const json& i = Field(pair, "interval");
        pairs.push_back({Str(pair, "simpler"), Str(pair, "other"),
                         Field(pair, "other_contains_simpler").get<bool>() ? "yes" : "",
                         Num(100.0 * Field(pair, "difference").get<double>(), 3) + " [" +
                             Num(100.0 * i.at(0).get<double>(), 3) + ", " + Num(100.0 * i.at(1).get<double>(), 3) + "]",
                         Str(pair, "lower"), Num(Field(pair, "p_holm"), 3),
                         Field(pair, "decisive").get<bool>() ? "yes" : "no"});
        decisive.push_back(Field(pair, "decisive").get<bool>());
      }
      page.Paragraph("Held-out comparison: " + Str(Field(rec, "rule"), "text") + ".");
      page.Table({"simpler", "other", "contains", "other lower by [%] (95 % interval)", "lower", "p (Holm)",
                  "decisive"},
                 pairs, decisive);
    }
    page.Paragraph("Recommended: " + Str(rec, "reason"));
  }
  if (Field(g, "nested").is_object())
    page.Paragraph("Nested: " + Str(Field(g, "nested"), "law") + " tuned first, objective " +
                   Num(Field(Field(g, "nested"), "value")) + "; " + Str(Field(g, "nested"), "note"));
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
  page.Heading(2, "Validation on " + Num(Field(Field(v, "gains"), "members")) + " held-out members");
  page.Paragraph(Str(v, "conditions"));
  std::vector<const json*> sets = {&Field(v, "gains")};
  for (const auto& b : Field(v, "baselines"))
    if (b.is_object()) sets.push_back(&b);
  std::vector<std::string> header = {"metric", "unit"};
  for (const json* s : sets) header.push_back(Str(*s, "label"));
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> objective = {"objective", "-"};
  for (const json* s : sets) objective.push_back(Num(Field(Field(*s, "objective"), "value")));
  rows.push_back(objective);
  const json& metrics = Field(Field(v, "gains"), "metrics");
  for (const auto& [metric, stats] : metrics.items()) {
    std::vector<std::string> row = {metric + " (mean)", Str(stats, "unit")};
    for (const json* s : sets)
      row.push_back(Field(*s, "metrics").contains(metric) ? Num(Field(Field(Field(*s, "metrics"), metric), "mean")) : "-");
    rows.push_back(row);
  }
  std::vector<std::string> fails = {"failing members", "-"}, worst = {"worst member's share of a limit", "-"};
  for (const json* s : sets) {
    fails.push_back(Num(Field(*s, "failures")) + " of " + Num(Field(*s, "members")));
    worst.push_back(Num(Field(*s, "worst_margin")));
  }
  rows.push_back(fails);
  rows.push_back(worst);
  page.Table(header, rows);
  page.Paragraph(Str(Field(v, "gains"), "statement"));
  // The distributions: median, 90th percentile and worst member of each set.
  std::ostringstream figs;
  for (const char* metric : {"tail_rms", "torque_rms", "chattering", "convergence"}) {
    if (!metrics.contains(metric)) continue;
    std::vector<ChartSeries> series;
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const json& st = Field(Field(*sets[k], "metrics"), metric);
      ChartSeries s;
      s.name = Str((*sets[k]), "label");
      s.points = false;
      const double q[] = {0.5, 0.9, 1.0};
      const char* key[] = {"median", "p90", "worst"};
      for (int i = 0; i < 3; ++i)
        if (Field(st, key[i]).is_number()) s.x.push_back(q[i]), s.y.push_back(Field(st, key[i]).get<double>());
      series.push_back(s);
    }
    figs << SvgLineChart(std::string(metric) + ": median, 90th percentile and worst member", series,
                         "quantile of the held-out members", metric + std::string(" [") +
                             Str(Field(metrics, metric), "unit") + "]",
                         true);
  }
  page.Raw("<div class=\"figs\">" + figs.str() + "</div>");
}

void StressSection(Page& page, const json& s) {
  page.Heading(2, "Worst case found by stress");
  const json& w = Field(s, "worst");
  page.Paragraph("Worst cost " + Num(Field(w, "cost")) + " (" + Num(Field(s, "target")) + "), " +
                 Num(Field(s, "ratio_to_sampled_worst")) + " times the worst of " +
                 Num(Field(Field(s, "sampled"), "members")) + " sampled members; it " +
                 (Flag(w, "fails") ? "fails" : "does not fail") + " the criteria, share of a limit " +
                 Num(Field(w, "margin")) + ".");
  std::vector<std::vector<std::string>> rows;
  const json plant = Field(w, "plant");
  for (const auto& [k, val] : plant.items()) {
    int wheel = 0;
    const PlantParameter* p = FindPlantParameter(k, &wheel);
    rows.push_back({k, Num(val, 5), p != nullptr ? p->unit : ""});
  }
  rows.push_back({"control_period", Num(Field(w, "control_period"), 5), "s"});
  rows.push_back({"noise_seed", Num(Field(w, "noise_seed")), ""});
  page.Table({"worst member", "value", "unit"}, rows);
  if (w.contains("why")) page.Paragraph(Num(Field(w, "why")));
}

void ParamsSection(Page& page, const json& p) {
  page.Heading(2, "Identification: " + Str(p, "method"));
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> marked;
  const json parameters = Field(p, "parameters");
  for (const auto& [name, e] : parameters.items()) {
    if (!Flag(e, "used", true)) continue;
    const bool free = Flag(e, "free");
    const bool determined = Flag(e, "determined", true);
    rows.push_back({name, Num(Field(e, "value"), 5), free ? Num(Field(e, "std_error"), 3) : "fixed",
                    free ? "[" + Num(Field(e, "ci95"), 4) + "]" : "", Str(e, "unit"),
                    !free ? "" : (determined ? "determined" : "not determined")});
    marked.push_back(free && !determined);
  }
  page.Table({"parameter", "value", "standard error", "95 % interval", "unit", "by these data"}, rows, marked);
  page.Paragraph("A parameter is not determined when the data cannot tell its value: its interval is wide, its "
                 "leave-one-log-out refits disagree, or scaling it moves the prediction little (docs/identification.md).");
  // The fits: each held-out log run free and restarted from the measured
  // speeds every horizon, against holding the last speed (per wheel).
  const json& held = Field(Field(p, "validation"), "logs");
  if (!held.empty()) {
    std::vector<std::vector<std::string>> fits;
    for (const auto& log : held) {
      const json free_run = Field(log, "free_run"), restarted = Field(log, "restarted_every_horizon");
      fits.push_back({Str(log, "log"), Num(Field(free_run, "fit_percent"), 3),
                      Num(Field(restarted, "fit_percent"), 3), Num(Field(log, "persistence_baseline_fit_percent"), 3),
                      Num(Field(log, "horizon_s"))});
    }
    page.Table({"held-out log", "free-run fit [%] (wheel 1, 2)", "restarted every horizon [%]", "holding the last speed [%]",
                "horizon [s]"},
               fits);
  }
  const json& pred = Field(p, "prediction");
  std::map<double, std::pair<double, int>> model, hold;
  const json logs = Field(pred, "logs");
  for (const auto& log : logs) {
    const json horizons = Field(log, "horizons");
    for (const auto& h : horizons) {
      if (!Field(h, "fit_percent").is_number() || !Field(h, "samples").is_number()) continue;
      const double k = Field(h, "samples").get<double>();
      model[k].first += Field(h, "fit_percent").get<double>(), ++model[k].second;
      if (Field(h, "persistence_fit_percent").is_number())
        hold[k].first += Field(h, "persistence_fit_percent").get<double>(), ++hold[k].second;
    }
  }
  if (!model.empty()) {
    ChartSeries m{"the identified model", {}, {}, false}, h{"holding the last speed", {}, {}, false};
    for (const auto& [k, s] : model) m.x.push_back(k), m.y.push_back(s.first / s.second);
    for (const auto& [k, s] : hold) h.x.push_back(k), h.y.push_back(s.first / s.second);
    page.Raw(SvgLineChart("Prediction fit on the " + (Str(pred, "data").empty() ? std::string("held-out") : Str(pred, "data")) + " logs (mean over logs)",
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
    // Decades; within less than two of them 1-2-5 steps, and within less
    // than one of those round values of the linear span.
    for (double d = std::ceil(y0); d <= y1; d += std::max(1.0, std::ceil((y1 - y0) / 6.0))) yt.push_back(d);
    if (yt.size() < 2) {
      yt.clear();
      for (double d = std::floor(y0); d <= std::ceil(y1); d += 1.0)
        for (double m : {1.0, 2.0, 5.0})
          if (const double t = d + std::log10(m); t >= y0 && t <= y1) yt.push_back(t);
    }
    if (yt.size() < 2) {
      yt.clear();
      for (double v : Ticks(std::pow(10.0, y0), std::pow(10.0, y1)))
        if (v > 0.0 && std::log10(v) >= y0 && std::log10(v) <= y1) yt.push_back(std::log10(v));
    }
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
  double legend_y = T + 14;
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
    // The name whole, wrapped at spaces into lines of 30 characters.
    std::vector<std::string> lines(1);
    std::istringstream words(s.name);
    for (std::string w; words >> w;) {
      if (!lines.back().empty() && lines.back().size() + 1 + w.size() > 30) lines.emplace_back();
      lines.back() += (lines.back().empty() ? "" : " ") + w;
    }
    const double ly = legend_y;
    os << "<line x1=\"" << W - R + 10 << "\" x2=\"" << W - R + 30 << "\" y1=\"" << ly - 4 << "\" y2=\"" << ly - 4
       << "\" stroke=\"" << colour << "\" stroke-width=\"3\"/><text x=\"" << W - R + 35 << "\" y=\"" << ly << "\">";
    for (std::size_t l = 0; l < lines.size(); ++l)
      os << "<tspan x=\"" << W - R + 35 << "\" dy=\"" << (l == 0 ? 0 : 14) << "\">" << HtmlEscape(lines[l]) << "</tspan>";
    os << "</text>\n";
    legend_y += 18 + 14 * static_cast<double>(lines.size() - 1);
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
  if (in.gains.is_object()) title += ": " + Str(in.gains, "controller_type") + " on " + Str(in.gains, "scenario");
  else if (in.params.is_object()) title += ": identification";
  page.Heading(1, title);
  if (in.options.is_array() && !in.options.empty()) {
    page.Heading(2, "How it was run: asmc " + in.command);
    std::vector<std::vector<std::string>> rows;
    for (const auto& o : in.options)
      if (o.is_array() && o.size() == 2 && o[0].is_string() && o[1].is_string())
        rows.push_back({o[0].get<std::string>(), o[1].get<std::string>()});
    page.Table({"option", "value"}, rows);
  }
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
