#pragma once
// The fixture of the end-to-end tests: a folder of its own per test, and
// asmc run as a process with its exit status and both streams.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One flat folder: a parameterised test's name holds '/' ("Name/3"),
    // which would leave its parent folder behind after remove_all.
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::temp_directory_path() / ("asmc_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs asmc with `args`; with `in_folder`, from the test's folder (so a
  /// default output path would land where the test looks).
  Result Run(const std::string& args, bool in_folder = false) {
    return RunShell((in_folder ? "cd " + dir_.string() + " && " : std::string()) + ASMC_BINARY + " " + args);
  }

  /// Runs a shell command line, its streams caught.
  Result RunShell(const std::string& command) {
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    const std::string cmd = "{ " + command + "; } >" + out + " 2>" + err;
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  static std::string Slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  /// Every file under dir_ except the inputs written by the test.
  std::vector<std::string> Outputs(const std::vector<std::string>& inputs) {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string p = e.path().string();
      if (std::find(inputs.begin(), inputs.end(), p) == inputs.end()) found.push_back(p);
    }
    return found;
  }

  fs::path dir_;
};

