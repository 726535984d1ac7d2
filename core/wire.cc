#include "core/wire.h"

#include "core/wire_fields.h"

#include <array>
#include <tuple>
#include <type_traits>

namespace asmc::wire {

namespace {

constexpr std::size_t kMaxCount = std::size_t{1} << 28;

// One value as core/wire_fields.h says it travels.
template <typename T>
void PutValue(Writer& w, const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    w.PutString(v);
  } else if constexpr (kHasFields<T>) {
    ForEachSentField(v, [&w](const auto& e) { PutValue(w, e); });
  } else if constexpr (kIsTuple<T>) {
    std::apply([&w](const auto&... e) { (PutValue(w, e), ...); }, v);
  } else if constexpr (kIsVector<T>) {
    w.Put(static_cast<std::uint64_t>(v.size()));
    for (const auto& e : v) PutValue(w, e);
  } else if constexpr (kIsArray<T> && !std::is_trivially_copyable_v<T>) {
    for (const auto& e : v) PutValue(w, e);
  } else {
    static_assert(std::is_trivially_copyable_v<T>, "give this type a list in core/wire_fields.h");
    w.Put(v);
  }
}

template <typename T>
void GetValue(Reader& r, T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    v = r.GetString();
  } else if constexpr (kHasFields<T>) {
    ForEachSentField(v, [&r](auto& e) { GetValue(r, e); });
  } else if constexpr (kIsTuple<T>) {
    std::apply([&r](auto&... e) { (GetValue(r, e), ...); }, v);
  } else if constexpr (kIsVector<T>) {
    using E = typename T::value_type;
    const auto n = r.Get<std::uint64_t>();
    // Each element takes at least its bytes (a string its length's 8).
    constexpr std::size_t least = std::is_trivially_copyable_v<E> ? sizeof(E) : sizeof(std::uint64_t);
    if (n > kMaxCount || n * least > r.Left())
      throw std::runtime_error("malformed message: " + std::to_string(n) + " elements in " +
                               std::to_string(r.Left()) + " bytes");
    v.resize(static_cast<std::size_t>(n));
    for (auto& e : v) GetValue(r, e);
  } else if constexpr (kIsArray<T> && !std::is_trivially_copyable_v<T>) {
    for (auto& e : v) GetValue(r, e);
  } else {
    v = r.Get<T>();
  }
}

}  // namespace

void Writer::PutString(const std::string& s) {
  Put(static_cast<std::uint64_t>(s.size()));
  bytes_.append(s);
}

void Reader::Need(std::size_t n) const {
  if (n > data_.size() - at_)
    throw std::runtime_error("malformed message: " + std::to_string(n) + " bytes wanted at byte " +
                             std::to_string(at_) + " of " + std::to_string(data_.size()));
}

std::string Reader::GetString() {
  const auto n = Get<std::uint64_t>();
  Need(n);
  std::string s(data_.substr(at_, n));
  at_ += n;
  return s;
}

void Reader::ExpectEnd() const {
  if (!AtEnd())
    throw std::runtime_error("malformed message: " + std::to_string(data_.size() - at_) + " bytes left over");
}

void Put(Writer& w, const PlatformParams& p) { PutValue(w, p); }

PlatformParams GetPlatform(Reader& r) {
  PlatformParams p;
  GetValue(r, p);
  return p;
}

void PutEvaluationScenario(Writer& w, const Scenario& s) { PutValue(w, s); }

Scenario GetEvaluationScenario(Reader& r) {
  Scenario s;
  GetValue(r, s);
  return s;
}

void Put(Writer& w, const EnsembleMember& m) { PutValue(w, m); }

EnsembleMember GetMember(Reader& r) {
  EnsembleMember m;
  GetValue(r, m);
  return m;
}

// The metrics travel as their rows list them (core/metrics.h).
void Put(Writer& w, const RunMetrics& m) {
  ForEachMetric(m, [&w](const MetricRow&, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>)
      w.PutString(v);
    else
      w.Put(v);
  });
}

RunMetrics GetMetrics(Reader& r) {
  RunMetrics m;
  ForEachMetric(m, [&r](const MetricRow&, auto& v) {
    using T = std::remove_reference_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::string>) {
      v = r.GetString();
    } else if constexpr (std::is_array_v<T>) {
      const auto a = r.Get<std::array<double, 2>>();
      v[0] = a[0], v[1] = a[1];
    } else {
      v = r.Get<T>();
    }
  });
  return m;
}

std::uint64_t Fingerprint(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace asmc::wire
