#include "app/module.h"

#include <dlfcn.h>

#include <filesystem>

namespace asmc::app {

void* LoadModule(const char* file, bool global, std::string* error) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::string tried;
  for (const std::filesystem::path& p :
       {exe.parent_path() / file, exe.parent_path().parent_path() / "lib" / "asmc" / file}) {
    if (void* module = ::dlopen(p.c_str(), RTLD_NOW | (global ? RTLD_GLOBAL : RTLD_LOCAL))) return module;
    tried += (tried.empty() ? "" : "; ") + std::string(::dlerror());
  }
  if (error) *error = tried;
  return nullptr;
}

}  // namespace asmc::app
