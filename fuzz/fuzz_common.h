#pragma once
/// What every fuzz harness shares: the input written to a file of this
/// process (the readers take paths, as the commands do), and the rule that
/// bad input may only end as a one-line input error. Any other exception
/// escapes and libFuzzer reports it as a crash.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "app/errors.h"

namespace asmc::fuzz {

/// The input file of this process, removed when the harness exits
/// (libFuzzer ends with exit()), under $TMPDIR or /tmp.
class InputPath {
 public:
  explicit InputPath(const char* extension) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/asmc-fuzz-" + std::to_string(::getpid()) + extension;
  }
  ~InputPath() { std::remove(path_.c_str()); }
  InputPath(const InputPath&) = delete;
  InputPath& operator=(const InputPath&) = delete;
  const std::string& str() const { return path_; }

 private:
  std::string path_;
};

/// The input as a file; the same path for every run of this process.
inline const std::string& InputFile(const uint8_t* data, std::size_t size, const char* extension) {
  static const InputPath path(extension);
  std::ofstream out(path.str(), std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.str();
}

/// Runs `read`; the input errors the commands report with exit 2 are fine.
template <typename F>
int Expect(F&& read) {
  try {
    read();
  } catch (const app::InputError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}

}  // namespace asmc::fuzz
