#pragma once
/// asmc's command line, in-process: the subcommands, their option tables and
/// their dispatch. The asmc binary (cli/main.cc) and the Python module
/// (python/) run it.

#include <string>
#include <vector>

namespace asmc::app {

/// Parses `args` (the words after the program's name) as asmc does and runs
/// the subcommand; returns its exit status. Bad input throws InputError (or
/// std::invalid_argument from a library's check), a stop before anything is
/// written asmc::Stopped; --help and --version print and return 0.
int RunArgs(const std::vector<std::string>& args);

/// RunArgs with every failure as one line on stderr and its own exit status
/// (commands.h, cluster.h, module.h); a defect is reported as one.
int RunCommandLine(int argc, char** argv);

}  // namespace asmc::app
