#pragma once
/// A compact binary form of what one ensemble evaluation needs and gives:
/// the parts of a scenario that a run reads, the members, and their
/// metrics. Ranks of one MPI job run the same build, so doubles travel as
/// their bytes and come back bit for bit. A message that is cut short or
/// does not parse throws std::runtime_error; it never reads past its end.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/scenario.h"

namespace asmc::wire {

/// Appends plain values to a byte string.
class Writer {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "Put takes plain values; give other types a function");
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void PutString(const std::string& s);
  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what a Writer wrote, in the same order.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : data_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T));
    T value;
    std::memcpy(&value, data_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string GetString();
  bool AtEnd() const { return at_ == data_.size(); }
  /// Bytes not read yet.
  std::size_t Left() const { return data_.size() - at_; }
  /// Throws unless every byte was read.
  void ExpectEnd() const;

 private:
  void Need(std::size_t n) const;
  std::string_view data_;
  std::size_t at_ = 0;
};

void Put(Writer& w, const PlatformParams& p);
PlatformParams GetPlatform(Reader& r);

/// The structs travel by their lists of members (core/wire_fields.h).
/// The scenario as a run reads it: controller, nominal model, trajectory,
/// simulation, metrics, initial state, the plant engine and the ground (not
/// the plant, the ensemble spec, the labels, the record options or the
/// link's faults, which an evaluation does not use).
void PutEvaluationScenario(Writer& w, const Scenario& s);
Scenario GetEvaluationScenario(Reader& r);

void Put(Writer& w, const EnsembleMember& m);
EnsembleMember GetMember(Reader& r);

void Put(Writer& w, const RunMetrics& m);
RunMetrics GetMetrics(Reader& r);

/// FNV-1a of a byte string: what tells a rank its members are unchanged.
std::uint64_t Fingerprint(std::string_view bytes);

}  // namespace asmc::wire
