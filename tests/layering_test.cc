// The layers of docs/architecture.md, section 1: which folders each
// folder's sources may include ("folder/file.h"), read from the sources
// themselves, so that an include against the picture fails here.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

/// The folders the sources under `folder` include, with one file that does.
std::map<std::string, std::string> IncludedFolders(const std::string& folder) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(ASMC_SOURCE_DIR) / folder)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("#include \"", 0) != 0) continue;
      const std::string path = line.substr(10, line.find('"', 10) - 10);
      const std::size_t slash = path.find('/');
      if (slash == std::string::npos) continue;  // beside the file (or C text a generator writes)
      out.emplace(path.substr(0, slash), entry.path().filename().string());
    }
  }
  return out;
}

TEST(LayeringTest, EveryFolderIncludesOnlyTheLayersBelowIt) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {"core"}},
      {"contact", {"core", "contact"}},
      {"tuning", {"core", "tuning"}},
      {"identification", {"core", "identification"}},
      {"deploy", {"core", "deploy"}},
      {"cluster", {"core", "cluster"}},
      {"app", {"app", "core", "tuning", "identification", "deploy", "cluster"}},
      {"cli", {"cli", "app", "core", "tuning", "identification", "deploy", "cluster", "contact"}},
      // The Python package and the benchmarks are clients of the jobs and the
      // libraries, never of the command line.
      {"python", {"python", "app", "core", "tuning", "identification", "contact"}},
      {"benchmarks", {"benchmarks", "app", "core", "tuning", "identification", "tests", "contact"}},
  };
  for (const auto& [folder, may] : allowed) {
    const auto included = IncludedFolders(folder);
    EXPECT_TRUE(included.count(folder) > 0 || folder == "python" || folder == "benchmarks")
        << folder << " includes none of its own headers";
    for (const auto& [other, file] : included)
      EXPECT_TRUE(may.count(other) > 0) << folder << "/" << file << " includes " << other
                                        << "/: against the layers of docs/architecture.md";
  }
}

// The check itself sees an include: core's sources include core/ headers.
TEST(LayeringTest, TheScanFindsTheIncludes) {
  const auto core = IncludedFolders("core");
  ASSERT_EQ(core.count("core"), 1U);
  EXPECT_EQ(IncludedFolders("deploy").count("core"), 1U);
}

}  // namespace
