#include "app/pil.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "app/errors.h"
#include "app/export.h"
#include "app/file_io.h"
#include "deploy/pil.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTargetFlags = "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -O2 -std=c99";

/// A program on the PATH.
bool OnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
  return false;
}

/// A command's standard output and error, and its exit status.
std::string Capture(const std::string& command, int* status) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw InputError("cannot run '" + command + "': " + std::strerror(errno));
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int raw = pclose(pipe);
  *status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
  return out;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

/// The text column of arm-none-eabi-size's output for one file.
double TextBytes(const std::string& size_output) {
  std::istringstream in(size_output);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  double text = 0.0;
  if (std::sscanf(line.c_str(), "%lf", &text) != 1) throw std::runtime_error("arm-none-eabi-size: " + size_output);
  return text;
}

nlohmann::json ReplayJson(const deploy::PilRun& run, const deploy::PilRun::Replay& r, double tolerance) {
  return {{"file", r.file},
          {"steps", r.steps},
          {"largest_torque_difference_nm", r.worst},
          {"tolerance_nm", tolerance},
          {"passed", r.worst <= tolerance},
          {"instructions_per_step", run.InstructionsPerStep(r)}};
}

}  // namespace

PilSummary PilJob(const PilOptions& options, const Hooks& hooks) {
  if (options.request.gains_file.empty()) throw InputError("--gains: the gain set to run on the target is required");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  for (const auto& [program, package] : {std::pair<const char*, const char*>{"arm-none-eabi-gcc", "gcc-arm-none-eabi "
                                                                                                   "and libnewlib-arm-none-eabi"},
                                         {"arm-none-eabi-size", "binutils-arm-none-eabi"},
                                         {"qemu-system-arm", "qemu-system-arm"}})
    if (!OnPath(program))
      throw InputError(std::string("pil: ") + program + " is not installed; install " + package +
                       " (scripts/install_deps.sh installs them)");
  ExportOptions ex;
  ex.request = options.request;
  ex.replay_duration = options.replay_duration;
  const ExportSummary exported = ExportJob(ex, hooks);
  const ScratchFolder scratch("pil");
  const fs::path dir(scratch.path());
  auto put = [&dir](const char* name, const std::string& text) { WriteTextNow((dir / name).string(), text); };
  put("asmc_controller.h", exported.header);
  put("asmc_replay.csv", exported.replay);
  if (!exported.replay_counts.empty()) put("asmc_replay_counts.csv", exported.replay_counts);
  put("startup.c", deploy::kPilStartup);
  put("m4.ld", deploy::kPilLinkerScript);
  put("pil_main.c", deploy::kPilHarness);
  put("size_probe.c", deploy::kPilSizeProbe);
  const std::string cd = "cd '" + dir.string() + "' && ";
  const std::string flags = std::string(kTargetFlags) + " -DASMC_REAL=" + options.real;
  int status = 0;
  // The controller alone, as a user's build would take it: clean under
  // -Wall -Wextra -pedantic -Werror on the target's compiler too.
  const std::string probe =
      Capture(cd + "arm-none-eabi-gcc " + flags + " -Wall -Wextra -pedantic -Werror -c size_probe.c -o size_probe.o",
              &status);
  if (status != 0) throw InputError("pil: the controller does not build for the Cortex-M4F: " + FirstLine(probe));
  const std::string link = Capture(cd + "arm-none-eabi-gcc " + flags +
                                       " -ffunction-sections -fdata-sections pil_main.c startup.c -T m4.ld "
                                       "-Wl,--gc-sections --specs=nano.specs --specs=rdimon.specs -nostartfiles "
                                       "-u _printf_float -u _scanf_float -lm -lrdimon -o pil.elf",
                                   &status);
  if (status != 0) throw InputError("pil: the target program does not build: " + FirstLine(link));
  const double controller_bytes = TextBytes(Capture(cd + "arm-none-eabi-size size_probe.o", &status));
  const double program_bytes = TextBytes(Capture(cd + "arm-none-eabi-size pil.elf", &status));
  if (hooks.stop && hooks.stop->load()) throw Stopped();
  char timeout[32];
  std::snprintf(timeout, sizeof timeout, "%.0f", options.timeout);
  const std::string qemu = "timeout -s KILL " + std::string(timeout) +
                           " qemu-system-arm -M mps2-an386 -nographic -monitor none -icount shift=0 "
                           "-semihosting-config enable=on,target=native -kernel pil.elf";
  const std::string output = Capture(cd + qemu, &status);
  if (status == 128 + 9 || status == 137)
    throw InputError("pil: the emulated run took longer than --timeout " + std::string(timeout) + " s");
  deploy::PilRun run;
  try {
    run = deploy::ParsePilOutput(output);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("pil: ") + e.what() + " (QEMU said: " + FirstLine(output) + ")");
  }
  const double tolerance = options.Tolerance();
  const Scenario& sc = exported.loaded.scenario;
  PilSummary s;
  nlohmann::json& j = s.document;
  j["format"] = "asmc-pil/1";
  j["gains"] = options.request.gains_file;
  j["law"] = sc.controller.type;
  j["switching"] = ToString(sc.controller.switching);
  j["real"] = options.real;
  j["control_period_s"] = sc.simulation.control_period;
  j["replay_duration_s"] = options.replay_duration;
  j["target"] = {{"cpu", "Cortex-M4F"},
                 {"board", "QEMU mps2-an386"},
                 {"flags", kTargetFlags},
                 {"compiler", "arm-none-eabi-gcc " + FirstLine(Capture("arm-none-eabi-gcc -dumpversion", &status))},
                 {"emulator", FirstLine(Capture("qemu-system-arm --version", &status))},
                 {"timing", "QEMU -icount shift=0; the SysTick at the processor clock, calibrated on a loop of 200000 "
                            "instructions"}};
  j["calibration"] = {{"instructions", 200000}, {"ticks", run.calibration_ticks}};
  j["code_size_bytes"] = {{"controller", controller_bytes}, {"program", program_bytes}};
  j["replay"] = ReplayJson(run, run.replay, tolerance);
  s.passed = run.replay.worst <= tolerance;
  if (!exported.replay_counts.empty()) {
    if (run.counts.steps <= 0) throw InputError("pil: the target program printed no result for the counts' replay");
    j["counts_replay"] = ReplayJson(run, run.counts, tolerance);
    s.passed = s.passed && run.counts.worst <= tolerance;
  }
  j["passed"] = s.passed;
  return s;
}

std::string PilSummary::Text() const {
  const nlohmann::json& j = document;
  std::ostringstream os;
  os.precision(3);
  auto line = [&](const char* what, const nlohmann::json& r) {
    os << "  " << what << ": " << r["steps"].get<long>() << " steps, largest torque difference "
       << r["largest_torque_difference_nm"].get<double>() << " N m (tolerance " << r["tolerance_nm"].get<double>()
       << (r["passed"].get<bool>() ? ", within" : ", BEYOND") << "), " << std::fixed << std::setprecision(0)
       << r["instructions_per_step"].get<double>() << " instructions a step\n";
    os << std::defaultfloat << std::setprecision(3);
  };
  os << "pil: " << j["law"].get<std::string>() << " (" << j["switching"].get<std::string>() << ") of "
     << j["gains"].get<std::string>() << " on a Cortex-M4F (QEMU mps2-an386), " << j["real"].get<std::string>()
     << "\n";
  line("replay", j["replay"]);
  if (j.contains("counts_replay")) line("from encoder counts", j["counts_replay"]);
  os << "  code: controller " << std::lround(j["code_size_bytes"]["controller"].get<double>()) << " bytes, program "
     << std::lround(j["code_size_bytes"]["program"].get<double>()) << " bytes\n";
  return os.str();
}

std::string PilSummary::Markdown() const {
  const nlohmann::json& j = document;
  std::ostringstream m;
  m.precision(3);
  m << "# Processor in the loop: " << j["gains"].get<std::string>() << "\n\n"
    << j["law"].get<std::string>() << " (" << j["switching"].get<std::string>() << "), "
    << j["real"].get<std::string>() << ", on a Cortex-M4F (QEMU mps2-an386, " << j["target"]["compiler"].get<std::string>()
    << ", `" << j["target"]["flags"].get<std::string>() << "`).\n\n"
    << "| replay | steps | largest torque difference [N m] | tolerance [N m] | instructions a step |\n"
    << "|---|---|---|---|---|\n";
  for (const char* k : {"replay", "counts_replay"}) {
    if (!j.contains(k)) continue;
    const nlohmann::json& r = j[k];
    m << "| " << r["file"].get<std::string>() << " | " << r["steps"].get<long>() << " | "
      << r["largest_torque_difference_nm"].get<double>() << " | " << r["tolerance_nm"].get<double>() << " | "
      << std::lround(r["instructions_per_step"].get<double>()) << " |\n";
  }
  m << "\nCode size: the controller " << std::lround(j["code_size_bytes"]["controller"].get<double>())
    << " bytes, the program " << std::lround(j["code_size_bytes"]["program"].get<double>()) << " bytes (text).\n";
  return m.str();
}

}  // namespace asmc::app
