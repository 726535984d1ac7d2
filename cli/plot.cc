#include "cli/plot.h"

#include <sys/wait.h>

#include <csignal>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/errors.h"
#include "cli/file_io.h"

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

TempDataFile::TempDataFile(const std::string& dir, const std::string& stem, const std::string& text) {
  EnsureDirectory(dir);
  path_ = (fs::path(dir) / ("." + stem + ".plotdata")).string();
  registered_ = std::make_unique<TemporaryPath>(path_);
  std::ofstream out(path_, std::ios::trunc);
  out << text;
  if (!out) throw MakeInputError(path_, "cannot write plot data");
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
  // The shell's own "not found" would be a second error line: look first.
  FILE* pipe = popen("command -v gnuplot >/dev/null 2>&1 || exit 127; exec gnuplot >/dev/null 2>&1", "w");
  if (!pipe) {
    sigaction(SIGPIPE, &previous, nullptr);
    throw InputError("gnuplot: cannot start it (install gnuplot-nox with scripts/install_deps.sh)");
  }
  const std::string text = script.str();
  std::fwrite(text.data(), 1, text.size(), pipe);
  const int status = pclose(pipe);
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

void PlotRun(const std::vector<LogRow>& log, const std::string& dir, const std::string& title,
             const GainBounds& bounds) {
  std::ostringstream data;
  data.precision(9);
  for (const LogRow& r : log) {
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

}  // namespace asmc::app
