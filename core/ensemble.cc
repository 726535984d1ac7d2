#include "core/ensemble.h"

#include <cmath>
#include <sstream>

namespace asmc {

std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double UniformUnit(std::uint64_t& state) {
  state = MixSeed(state, 0);
  return static_cast<double>(state >> 11) * 0x1.0p-53;
}

std::string UncertaintyBox::Validate() const {
  const std::pair<const char*, Range> ranges[] = {
      {"m_c", m_c}, {"I_zzc", I_zzc}, {"I_yy", I_yy}, {"F_v", F_v}, {"F_s", F_s}};
  for (const auto& [key, r] : ranges) {
    std::ostringstream os;
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) {
      os << key << ": bounds must be finite numbers";
      return os.str();
    }
    if (r.lo > r.hi) {
      os << key << ": lower bound " << r.lo << " is above upper bound " << r.hi;
      return os.str();
    }
    const bool positive = key[0] != 'F';
    if (positive ? !(r.lo > 0.0) : !(r.lo >= 0.0)) {
      os << key << ": lower bound must be " << (positive ? "> 0" : ">= 0") << " (got " << r.lo << ")";
      return os.str();
    }
  }
  return {};
}

std::string EnsembleSpec::Validate() const {
  std::ostringstream os;
  if (size < 0 || size > 1000000) {
    os << "size: must be a whole number in [0, 1000000] (got " << size << ")";
    return os.str();
  }
  if (size == 0 && !corners) {
    os << "size: must be at least 1 unless corners are added (got 0)";
    return os.str();
  }
  if (std::string msg = box.Validate(); !msg.empty()) return msg;
  return {};
}

namespace {

double Draw(const Range& r, std::uint64_t& state) { return r.lo + (r.hi - r.lo) * UniformUnit(state); }

}  // namespace

std::vector<EnsembleMember> DrawEnsemble(const PlatformParams& base, const EnsembleSpec& spec) {
  std::vector<EnsembleMember> members;
  members.reserve(static_cast<std::size_t>(spec.size) + (spec.corners ? 32 : 0));
  for (int k = 0; k < spec.size; ++k) {
    std::uint64_t state = MixSeed(spec.seed, static_cast<std::uint64_t>(k));
    EnsembleMember m;
    m.plant = base;
    m.plant.m_c = Draw(spec.box.m_c, state);
    m.plant.I_zzc = Draw(spec.box.I_zzc, state);
    m.plant.I_yy = Draw(spec.box.I_yy, state);
    for (int i = 0; i < 2; ++i) m.plant.F_v[i] = Draw(spec.box.F_v, state);
    for (int i = 0; i < 2; ++i) m.plant.F_s[i] = Draw(spec.box.F_s, state);
    m.noise_seed = MixSeed(state, 1);
    m.label = "random " + std::to_string(k);
    members.push_back(std::move(m));
  }
  if (spec.corners) {
    for (int c = 0; c < 32; ++c) {
      EnsembleMember m;
      m.plant = base;
      auto pick = [c](int bit, const Range& r) { return (c >> bit) & 1 ? r.hi : r.lo; };
      m.plant.m_c = pick(0, spec.box.m_c);
      m.plant.I_zzc = pick(1, spec.box.I_zzc);
      m.plant.I_yy = pick(2, spec.box.I_yy);
      m.plant.F_v = {pick(3, spec.box.F_v), pick(3, spec.box.F_v)};
      m.plant.F_s = {pick(4, spec.box.F_s), pick(4, spec.box.F_s)};
      m.noise_seed = MixSeed(spec.seed, 1000000 + static_cast<std::uint64_t>(c));
      m.label = "corner " + std::to_string(c);
      members.push_back(std::move(m));
    }
  }
  return members;
}

}  // namespace asmc
