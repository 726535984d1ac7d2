#pragma once
/// Scenario files embedded at build time from scenarios/*.yaml, so the
/// binary runs the built-in scenarios from any folder.

#include <vector>

namespace asmc::app {

struct BuiltinScenario {
  const char* name;  ///< file name without .yaml
  const char* text;  ///< the YAML
};

const std::vector<BuiltinScenario>& BuiltinScenarios();

}  // namespace asmc::app
