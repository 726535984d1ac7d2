#include "cli/plot.h"

#include <sys/statvfs.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "app/cleanup.h"
#include "app/errors.h"
#include "app/file_io.h"

namespace asmc::app {

namespace fs = std::filesystem;

const char* DistinctColour(std::size_t k) {
  // Tableau's 10 colours, then their light partners.
  static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                                         "#7f7f7f", "#bcbd22", "#17becf", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896",
                                         "#c5b0d5", "#c49c94", "#f7b6d2", "#c7c7c7", "#dbdb8d", "#9edae5"};
  return kColours[k % (sizeof kColours / sizeof kColours[0])];
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "''";
    else
      out += c;
  }
  return out + "'";
}

std::string GnuplotLiteral(const std::string& text) {
  std::string escaped;
  for (char c : text) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&') escaped += '\\';
    escaped += c;
  }
  return GnuplotQuote(escaped);
}

namespace {

/// A PNG ends with its IEND chunk; an SVG with its closing tag.
bool FigureIsComplete(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return false;
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".svg") == 0) {
    const std::size_t end = bytes.rfind("</svg>");
    return end != std::string::npos && bytes.find_first_not_of(" \t\r\n", end + 6) == std::string::npos;
  }
  static const char kIend[] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', '\xAE', 'B', '`', '\x82'};
  return bytes.size() > sizeof kIend && bytes.compare(0, 4, "\x89PNG") == 0 &&
         bytes.compare(bytes.size() - sizeof kIend, sizeof kIend, kIend, sizeof kIend) == 0;
}

/// "no space left on the device" where the folder's file system is full.
std::string FreeSpaceNote(const std::string& dir) {
  struct statvfs vfs {};
  if (::statvfs(dir.c_str(), &vfs) == 0 && static_cast<double>(vfs.f_bavail) * static_cast<double>(vfs.f_frsize) < 1048576.0)
    return std::string(std::strerror(ENOSPC)) + ": " + std::to_string(vfs.f_bavail * vfs.f_frsize / 1024) + " KiB free";
  return "the drawing stopped before its end";
}

}  // namespace

TempDataFile::TempDataFile(const std::string& dir, const std::string& stem, const std::string& text) {
  EnsureDirectory(dir);
  path_ = (fs::path(dir) / ("." + stem + ".plotdata")).string();
  registered_ = std::make_unique<TemporaryPath>(path_);
  std::ofstream out(path_, std::ios::trunc);
  errno = 0;
  out << text;
  out.close();
  if (!out) {
    // The destructor does not run for a constructor that throws.
    const std::string why = errno ? std::strerror(errno) : "write failed";
    std::error_code ec;
    fs::remove(path_, ec);
    throw MakeInputError(path_, "cannot write plot data (" + why + ")");
  }
}

TempDataFile::~TempDataFile() {
  std::error_code ec;
  fs::remove(path_, ec);
}

void RenderFigures(const std::string& dir, const std::vector<Figure>& figures) {
  EnsureDirectory(dir);
  std::ostringstream script;
  script << "set encoding utf8\n";
  std::vector<std::pair<std::string, std::string>> moves;
  std::vector<std::unique_ptr<TemporaryPath>> registered;
  for (const Figure& f : figures) {
    const fs::path target = fs::path(dir) / f.file;
    const std::string ext = target.extension().string();
    const std::string tmp = (fs::path(dir) / ("." + f.file + ".tmp" + ext)).string();
    if (ext == ".svg")
      script << "set terminal svg size " << f.size << " dynamic font 'Sans,12'\n";
    else
      script << "set terminal pngcairo size " << f.size << " font 'Sans,11'\n";
    script << "set output " << GnuplotQuote(tmp) << "\n"
           << "reset session\nset grid\nset key outside right top\n"
           << f.commands << "\nunset output\n";
    moves.emplace_back(tmp, target.string());
    registered.push_back(std::make_unique<TemporaryPath>(tmp));
  }
  // A gnuplot that is missing or fails closes the pipe early: the write must
  // then fail (EPIPE), not end the process by SIGPIPE with its temporaries.
  struct sigaction ignore {}, previous {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, &previous);
  // gnuplot reads the script from a pipe; the shell's own "not found" would
  // be a second error line: look first. The child is registered with the
  // signal cleanup, which stops it before it removes the temporaries it
  // would otherwise go on writing.
  int fds[2] = {-1, -1};
  char sh[] = "sh", dash_c[] = "-c", line[] = "command -v gnuplot >/dev/null 2>&1 || exit 127; exec gnuplot";
  char* const argv[] = {sh, dash_c, line, nullptr};
  const pid_t pid = ::pipe2(fds, O_CLOEXEC) == 0 ? ::fork() : -1;
  if (pid == 0) {  // only async-signal-safe calls until exec
    ::dup2(fds[0], 0);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
    ::execv("/bin/sh", argv);
    ::_exit(127);
  }
  if (pid < 0) {
    for (const int fd : fds)
      if (fd >= 0) ::close(fd);
    sigaction(SIGPIPE, &previous, nullptr);
    throw InputError("gnuplot: cannot start it (install gnuplot-nox with scripts/install_deps.sh)");
  }
  int status = -1;
  {
    const ChildProcess child(pid);
    ::close(fds[0]);
    const std::string text = script.str();
    WriteAll(fds[1], text.data(), text.size());  // fails (EPIPE) when gnuplot is gone: its status says why
    ::close(fds[1]);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  sigaction(SIGPIPE, &previous, nullptr);
  const bool ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    for (const auto& [tmp, target] : moves) {
      std::error_code ec;
      fs::remove(tmp, ec);
    }
    if (status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw InputError("gnuplot: not found (install gnuplot-nox with scripts/install_deps.sh)");
    throw InputError(dir + ": gnuplot failed to draw the figures");
  }
  // gnuplot ends with 0 when cairo could not write all of a figure (a full
  // disk): a figure without its last bytes is no figure.
  for (const auto& [tmp, target] : moves) {
    if (FigureIsComplete(tmp)) continue;
    const std::string why = FreeSpaceNote(dir);  // before the temporaries free their space
    std::error_code ec;
    for (const auto& [t, unused] : moves) fs::remove(t, ec);
    throw MakeInputError(target, "cannot write output: the figure was written short (" + why + ")");
  }
  for (const auto& [tmp, target] : moves) PlaceOutput(tmp, target);
}

GainBounds GainBounds::Of(const ControllerConfig& controller) {
  GainBounds b;
  VisitLaw(controller.Active(), [&b](const auto& law) {
    b.show = law.Adapts();
    for (int i = 0; i < 2; ++i) {
      b.k_min[i] = law.GainFloor(i);
      b.k_max[i] = law.GainCeiling(i);
    }
  });
  return b;
}

std::vector<std::size_t> PlotRows(std::size_t n, std::size_t columns,
                                  const std::function<double(std::size_t, std::size_t)>& value) {
  std::vector<std::size_t> rows;
  if (n <= kPlotRowsWhole) {
    rows.resize(n);
    for (std::size_t k = 0; k < n; ++k) rows[k] = k;
    return rows;
  }
  const std::size_t size = (n + kPlotBuckets - 1) / kPlotBuckets;
  std::vector<std::size_t> bucket;
  for (std::size_t from = 0; from < n; from += size) {
    const std::size_t to = std::min(n, from + size);
    bucket = {from, to - 1};
    for (std::size_t j = 0; j < columns; ++j) {
      std::size_t lo = from, hi = from;
      double lo_v = value(from, j), hi_v = lo_v;
      for (std::size_t k = from + 1; k < to; ++k) {
        const double v = value(k, j);
        if (v < lo_v) lo = k, lo_v = v;
        if (v > hi_v) hi = k, hi_v = v;
      }
      bucket.push_back(lo);
      bucket.push_back(hi);
    }
    std::sort(bucket.begin(), bucket.end());
    bucket.erase(std::unique(bucket.begin(), bucket.end()), bucket.end());
    rows.insert(rows.end(), bucket.begin(), bucket.end());
  }
  return rows;
}

void PlotRun(const std::vector<LogRow>& log, const std::string& dir, const std::string& title,
             const GainBounds& bounds) {
  std::ostringstream data;
  data.precision(9);
  const std::size_t width = log.empty() ? 0 : log.front().size();
  for (std::size_t k : PlotRows(log.size(), width, [&log](std::size_t row, std::size_t j) { return log[row][j]; })) {
    const LogRow& r = log[k];
    for (std::size_t j = 0; j < r.size(); ++j) data << r[j] << (j + 1 < r.size() ? ' ' : '\n');
  }
  const TempDataFile file(dir, "run", data.str());
  const std::string src = GnuplotQuote(file.path());
  const std::string t = GnuplotLiteral(title);
  // Columns: 1 t, 2 x, 3 y, 4 phi, 5-6 theta, 7-8 omega, 9-10 tau, 11-12 yd, 13-14 e, 15-16 s, 17-18 k.
  std::vector<Figure> figs;
  figs.push_back(
      {"trajectory.png", "set title " + t +
                             ".' : trajectory'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n"
                             "plot " +
                             src + " u 11:12 w l lw 2 dt 2 lc rgb '#000000' t 'reference y_d', " + src +
                             " u ($11+$13):($12+$14) w l lw 2 lc rgb '#d62728' t 'tracked point P_c', " +
                             src + " u 2:3 w l lw 1 lc rgb '#1f77b4' t 'axle midpoint P_0'"});
  figs.push_back({"errors.png", "set title " + t +
                                    ".' : tracking error'\nset xlabel 't [s]'\nset ylabel 'e [m]'\n"
                                    "plot " +
                                    src + " u 1:13 w l lw 2 t 'e_1', " + src + " u 1:14 w l lw 2 t 'e_2'"});
  std::string gains = "set title " + t + ".' : adapted gains'\nset xlabel 't [s]'\nset ylabel 'k [m/s^2]'\n";
  gains += "set offsets 0, 0, 1, 1\nplot " + src + " u 1:17 w l lw 2 lc rgb '#1f77b4' t 'k_1', " + src +
           " u 1:18 w l lw 2 lc rgb '#d62728' t 'k_2'";
  if (bounds.show) {
    char b[512];
    std::snprintf(b, sizeof b,
                  ", %g w l dt 3 lc rgb '#1f77b4' t 'K_{1,min}', %g w l dt 2 lc rgb '#1f77b4' t 'K_{1,max}', "
                  "%g w l dt 3 lc rgb '#d62728' t 'K_{2,min}', %g w l dt 2 lc rgb '#d62728' t 'K_{2,max}'",
                  bounds.k_min[0], bounds.k_max[0], bounds.k_min[1], bounds.k_max[1]);
    gains += b;
  }
  figs.push_back({"gains.png", gains});
  figs.push_back({"sliding.png", "set title " + t +
                                     ".' : sliding variables'\nset xlabel 't [s]'\nset ylabel 's [m/s]'\n"
                                     "plot " +
                                     src + " u 1:15 w l lw 1 t 's_1', " + src + " u 1:16 w l lw 1 t 's_2'"});
  figs.push_back({"torques.png", "set title " + t +
                                     ".' : wheel torques'\nset xlabel 't [s]'\nset ylabel 'tau [N m]'\n"
                                     "plot " +
                                     src + " u 1:9 w l lw 1 t 'tau_1 (right)', " + src +
                                     " u 1:10 w l lw 1 t 'tau_2 (left)'"});
  RenderFigures(dir, figs);
}

void PlotPath(const std::vector<LogRow>& log, const std::vector<ContactRow>& contact, const TerrainOptions& terrain,
              const std::string& dir, const std::string& title) {
  if (contact.size() != log.size()) throw std::logic_error("PlotPath: the contact log has another length");
  // Columns: 1-2 the reference, 3-4 the true tracked point (y_d + e_true),
  // 5-6 the tracked point the controller sees (y_d + e), 7-8 the wheels'
  // midpoint P0 as the controller read it (a friction patch acts where the
  // wheels are, d behind the tracked point).
  std::ostringstream data;
  data.precision(9);
  const auto path_value = [&](std::size_t k, std::size_t j) {
    const LogRow& r = log[k];
    const double v[8] = {r[10], r[11], r[10] + contact[k].e_true[0], r[11] + contact[k].e_true[1],
                         r[10] + r[12], r[11] + r[13], r[1], r[2]};
    return v[j];
  };
  for (std::size_t k : PlotRows(log.size(), 8, path_value)) {
    const LogRow& r = log[k];
    data << r[10] << ' ' << r[11] << ' ' << r[10] + contact[k].e_true[0] << ' ' << r[11] + contact[k].e_true[1]
         << ' ' << r[10] + r[12] << ' ' << r[11] + r[13] << ' ' << r[1] << ' ' << r[2] << '\n';
  }
  const TempDataFile file(dir, "path", data.str());
  const std::string src = GnuplotQuote(file.path());
  std::ostringstream g;
  g << "set title " << GnuplotLiteral(title + ": path on the terrain") << "\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nset key below\n";
  int object = 1;
  for (const FrictionPatch& p : terrain.patches) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "set object %d rect from %.9g,%.9g to %.9g,%.9g fc rgb '#9ecae1' fs solid 0.5 noborder back\n"
                  "set label %d 'mu %.3g' at %.9g,%.9g center front\n",
                  object, p.x_min, p.y_min, p.x_max, p.y_max, object, p.friction, 0.5 * (p.x_min + p.x_max),
                  0.5 * (p.y_min + p.y_max));
    g << b;
    ++object;
  }
  if (terrain.bump_height > 0.0)
    for (double x = terrain.bump_from; x <= terrain.bump_to + 1e-9; x += terrain.bump_spacing) {
      char b[160];
      std::snprintf(b, sizeof b, "set arrow from first %.9g, graph 0 to first %.9g, graph 1 nohead lc rgb '#8c564b' dt 3 back\n", x,
                    x);
      g << b;
    }
  if (terrain.slope > 0.0) {
    char b[200];
    std::snprintf(b, sizeof b, "set label 'uphill %.3g deg towards %.3g deg' at graph 0.02, graph 0.96 front\n",
                  terrain.slope, terrain.slope_heading);
    g << b;
  }
  g << "plot " << src << " u 1:2 w l lw 2 dt 2 lc rgb '#000000' t 'reference y_d', " << src
    << " u 7:8 w l lw 1 lc rgb '#9467bd' t 'P_0 (wheels) as the controller read it', " << src
    << " u 5:6 w l lw 1 lc rgb '#2ca02c' t 'P_c as the controller sees it', " << src
    << " u 3:4 w l lw 2 lc rgb '#d62728' t 'P_c, true'";
  RenderFigures(dir, {{"path.png", g.str(), "1100,650"}});
}

#ifdef ASMC_WITH_TUNING
std::string TraceFigure(const std::string& trace) {
  return (fs::path(trace).parent_path() / (fs::path(trace).stem().string() + ".png")).string();
}

void WriteTrace(const std::string& csv_path, const std::string& png_path, const std::vector<std::string>& names,
                const std::vector<double>& lower, const std::vector<double>& upper,
                const std::vector<std::vector<tuning::EvalRecord>>& jobs, const std::string& job_label,
                bool maximise) {
  std::ostringstream os;
  os.precision(17);
  os << "evaluation," << job_label << ",stage,time_s,cost,penalised,best";
  for (const auto& n : names) os << "," << n;
  os << "\n";
  std::ostringstream data;
  data.precision(10);
  int k = 0;
  for (std::size_t job = 0; job < jobs.size(); ++job) {
    double best = 0.0;
    std::vector<double> best_x;
    for (std::size_t i = 0; i < jobs[job].size(); ++i) {
      const auto& r = jobs[job][i];
      const double v = maximise ? -r.value.penalised : r.value.penalised;
      if (i == 0 || (maximise ? v > best : v < best)) {
        best = v;
        best_x = r.x;
      }
      ++k;
      os << k << "," << job << "," << r.stage << "," << r.time_s << "," << (maximise ? -r.value.cost : r.value.cost)
         << "," << v << "," << best;
      for (double x : r.x) os << "," << x;
      os << "\n";
      // Columns: evaluation, value, best, colour, then the best point's
      // variables scaled to their ranges.
      data << k << " " << v << " " << best << " " << (job * 2 + r.stage) % 8 + 1;
      for (std::size_t j = 0; j < best_x.size(); ++j)
        data << " " << (upper[j] > lower[j] ? (best_x[j] - lower[j]) / (upper[j] - lower[j]) : 0.5);
      data << "\n";
    }
  }
  WriteTextAtomically(csv_path, os.str());
  const fs::path png(png_path);
  const std::string dir = png.parent_path().empty() ? "." : png.parent_path().string();
  const TempDataFile file(dir, png.stem().string(), data.str());
  const std::string src = GnuplotQuote(file.path());
  std::ostringstream vars;
  for (std::size_t j = 0; j < names.size(); ++j)
    vars << (j ? ", " : "") << src << " u 1:" << 5 + j << " w steps lw 2 lc rgb '" << DistinctColour(j)
         << "' dt " << (j < 10 ? 1 : 2) << " t " << GnuplotLiteral(names[j]);
  // The candidates' colours: one legend entry per search job and stage.
  std::ostringstream keys;
  std::set<std::pair<std::size_t, int>> shown;
  for (std::size_t job = 0; job < jobs.size(); ++job)
    for (const auto& r : jobs[job])
      if (shown.insert({job, r.stage}).second)
        keys << ", NaN w p pt 7 ps 1 lc " << (static_cast<int>(job) * 2 + r.stage) % 8 + 1 << " t "
             << GnuplotLiteral(job_label + " " + std::to_string(job) + ", stage " + std::to_string(r.stage));
  std::string plot = "set multiplot layout 2,1\nset title " +
                     GnuplotLiteral(std::string(maximise ? "stress search" : "tuning convergence")) +
                     "\nset xlabel 'evaluation'\nset ylabel '" + (maximise ? "value" : "objective") +
                     "'\nset key outside right\nset logscale y\nplot " + src +
                     " u 1:($2 > 0 ? $2 : 1/0):4 w p pt 7 ps 0.4 lc variable notitle, " + src +
                     " u 1:($3 > 0 ? $3 : 1/0) w steps lw 2 lc rgb '#000000' t 'best so far'" + keys.str() + "\n"
                     "unset logscale y\nset title 'decision variables of the best point so far, each scaled to its search range'\n"
                     "set ylabel 'position in range'\nset yrange [-0.05:1.05]\nset key outside right\n";
  if (!names.empty()) plot += "plot " + vars.str() + "\n";
  plot += "unset multiplot\n";
  RenderFigures(dir, {{png.filename().string(), plot, "1000,950"}});
}

#endif

}  // namespace asmc::app
