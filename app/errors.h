#pragma once
/// Errors the front end reports to the user as one line and a non-zero exit.

#include <stdexcept>
#include <string>

namespace asmc::app {

/// Bad user input: a file, a key, a flag. The message is the whole line,
/// already naming the file and the key and saying what is allowed.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// "source: message", where source is a file path or a flag name.
inline InputError MakeInputError(const std::string& source, const std::string& message) {
  return InputError(source + ": " + message);
}

}  // namespace asmc::app
