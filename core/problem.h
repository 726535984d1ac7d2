#pragma once
/// What is wrong with an input value, with the key it concerns kept as data
/// (so a front end can find where the key came from without reading it back
/// out of the message). Validators return one; empty means valid.

#include <ostream>
#include <stdexcept>
#include <string>

namespace asmc {

/// An invariant of the code broke: a defect, never the user's input (the
/// front end reports it as an internal error with its own exit status).
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

struct Problem {
  std::string key;   ///< dotted key, e.g. "plant.m_c" or "controller.k_min[0]"; may be empty
  std::string what;  ///< what is allowed, and what was given; empty when there is no problem

  Problem() = default;
  Problem(std::string k, std::string w) : key(std::move(k)), what(std::move(w)) {}

  bool empty() const { return what.empty(); }
  explicit operator bool() const { return !what.empty(); }
  /// "key: what", the one line a user reads.
  std::string Text() const { return key.empty() ? what : key + ": " + what; }
  operator std::string() const { return Text(); }  // NOLINT: reads as the message wherever one is expected
  /// The same problem one level down: "section.key".
  Problem In(const std::string& section) const {
    return empty() ? Problem{} : Problem(key.empty() ? section : section + "." + key, what);
  }
  /// The key without a channel index: "controller.k_min[0]" -> "controller.k_min".
  std::string BaseKey() const { return key.substr(0, key.find('[')); }
  friend std::ostream& operator<<(std::ostream& os, const Problem& p) { return os << p.Text(); }
  friend bool operator==(const Problem& p, const std::string& text) { return p.Text() == text; }
};

}  // namespace asmc
