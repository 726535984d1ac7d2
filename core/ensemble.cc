#include "core/ensemble.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <bit>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/plant_registry.h"

namespace asmc {

std::vector<EnsembleMember> DrawHeldOut(const PlatformParams& base, EnsembleSpec spec, int size, std::uint64_t seed) {
  spec.size = size;
  spec.seed = seed;
  spec.corners = false;
  return DrawEnsemble(base, spec);
}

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

const Range* UncertaintyBox::Find(const std::string& key) const {
  const auto it = ranges.find(key);
  return it == ranges.end() ? nullptr : &it->second;
}

std::vector<std::pair<const PlantParameter*, Range>> UncertaintyBox::Ordered() const {
  std::vector<std::pair<const PlantParameter*, Range>> out;
  for (const PlantParameter& p : PlantParameters())
    if (const Range* r = Find(p.key)) out.emplace_back(&p, *r);
  return out;
}

Problem UncertaintyBox::Validate() const {
  for (const auto& [key, r] : ranges) {
    const PlantParameter* p = FindPlantParameter(key);
    std::ostringstream os;
    if (!p || p->key != key || !p->in_box) {
      std::string allowed;
      for (const PlantParameter& q : PlantParameters())
        if (q.in_box) allowed += (allowed.empty() ? "" : ", ") + q.key;
      return {key, "not a parameter a box can draw (one of " + allowed + ")"};
    }
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) return {key, "bounds must be finite numbers"};
    if (r.lo > r.hi) {
      os << "lower bound " << r.lo << " is above upper bound " << r.hi;
      return {key, os.str()};
    }
    for (double end : {r.lo, r.hi}) {
      if (std::string m = p->Check(end); !m.empty()) {
        os << "the range [" << r.lo << ", " << r.hi << "] leaves the parameter's own: " << m;
        return {key, os.str()};
      }
    }
  }
  return {};
}

Problem GaussianUncertainty::Validate() const {
  const std::size_t n = names.size();
  if (mean.size() != n || covariance.size() != n * n)
    return {"gaussian", "mean and covariance sizes do not match the names"};
  PlatformParams probe;
  for (const auto& name : names)
    if (!SetNamedParameter(probe, name, 0.0)) return {"gaussian", "unknown parameter '" + name + "'"};
  for (double v : mean)
    if (!std::isfinite(v)) return {"gaussian", "the mean must be finite"};
  Eigen::MatrixXd C(n, n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) C(a, b) = covariance[a * n + b];
  if (!C.allFinite() || (C - C.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + C.cwiseAbs().maxCoeff()))
    return {"gaussian", "the covariance must be finite and symmetric"};
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  if (n > 0 && eig.eigenvalues().minCoeff() < -1e-12 * std::max(1.0, eig.eigenvalues().maxCoeff()))
    return {"gaussian", "the covariance must be positive semi-definite"};
  return {};
}

Problem EnsembleSpec::Validate() const {
  std::ostringstream os;
  if (size < 0 || size > 1000000) {
    os << "must be a whole number in [0, 1000000] (got " << size << ")";
    return {"size", os.str()};
  }
  if (size == 0 && !corners) return {"size", "must be at least 1 unless corners are added (got 0)"};
  if (Problem p = box.Validate()) return p;
  if (corners && box.ranges.size() > 12) {
    os << "a box of " << box.ranges.size() << " ranges has too many corners (at most 12 ranges)";
    return {"corners", os.str()};
  }
  const std::pair<const char*, const Range*> events[] = {{"load_time", &load_time},
                                                          {"load_fraction", &load_fraction},
                                                          {"terrain_time", &terrain_time},
                                                          {"terrain_coulomb", &terrain_coulomb},
                                                          {"terrain_viscous", &terrain_viscous}};
  for (const auto& [key, r] : events) {
    if (!(std::isfinite(r->lo) && std::isfinite(r->hi) && r->lo <= r->hi)) {
      os << "must be [low, high] with finite low <= high (got [" << r->lo << ", " << r->hi << "])";
      return {key, os.str()};
    }
  }
  for (const Range* r : {&load_time, &terrain_time}) {
    if (r->lo < 0.0) {
      os << "must be [low, high] with 0 <= low <= high s (got [" << r->lo << ", " << r->hi << "])";
      return {r == &load_time ? "load_time" : "terrain_time", os.str()};
    }
  }
  if (!(load_fraction.lo > -0.9 && load_fraction.hi <= 10.0)) {
    os << "must lie in (-0.9, 10] (got [" << load_fraction.lo << ", " << load_fraction.hi << "])";
    return {"load_fraction", os.str()};
  }
  if (!DrawsLoad() && (load_fraction.lo != 0.0 || load_fraction.hi != 0.0))
    return {"load_fraction", "needs ensemble.load_time: when the load changes"};
  if (!DrawsTerrain() && (terrain_coulomb.lo != 0.0 || terrain_coulomb.hi != 0.0 || terrain_viscous.lo != 0.0 ||
                          terrain_viscous.hi != 0.0))
    return {"terrain_coulomb", "needs ensemble.terrain_time: when the terrain changes"};
  if (control_period.lo != 0.0 || control_period.hi != 0.0) {
    const Range& r = control_period;
    if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo > 0.0 && r.lo <= r.hi && r.hi <= 1.0)) {
      os << "must be [low, high] with 0 < low <= high <= 1 s (got [" << r.lo << ", " << r.hi << "])";
      return {"control_period", os.str()};
    }
  }
  if (gaussian.Enabled())
    if (Problem p = gaussian.Validate()) return p;
  return {};
}

namespace {

double Draw(const Range& r, std::uint64_t& state) { return r.lo + (r.hi - r.lo) * UniformUnit(state); }

/// Standard normal by Box-Muller from the portable uniform stream.
double Gaussian(std::uint64_t& state) {
  const double u1 = std::max(UniformUnit(state), 1e-300);
  const double u2 = UniformUnit(state);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// The member's control period from a stream of its own (0 when not drawn).
double DrawControlPeriod(const EnsembleSpec& spec, std::uint64_t state) {
  if (!spec.DrawsControlPeriod()) return 0.0;
  std::uint64_t stream = MixSeed(state, 2);
  return Draw(spec.control_period, stream);
}

/// The member's events from a stream of their own (none when not drawn),
/// so that the plants, noise seeds and periods of a seed are the same with
/// or without them.
PlantEvents DrawEvents(const EnsembleSpec& spec, std::uint64_t state) {
  PlantEvents e;
  std::uint64_t stream = MixSeed(state, 3);
  if (spec.DrawsLoad()) {
    e.load_time = Draw(spec.load_time, stream);
    e.load_fraction = Draw(spec.load_fraction, stream);
  }
  if (spec.DrawsTerrain()) {
    e.terrain_time = Draw(spec.terrain_time, stream);
    e.terrain_coulomb = Draw(spec.terrain_coulomb, stream);
    e.terrain_viscous = Draw(spec.terrain_viscous, stream);
  }
  return e;
}

std::vector<EnsembleMember> DrawGaussian(const PlatformParams& base, const EnsembleSpec& spec) {
  const GaussianUncertainty& g = spec.gaussian;
  const auto n = static_cast<Eigen::Index>(g.names.size());
  Eigen::MatrixXd C(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) C(a, b) = g.covariance[static_cast<std::size_t>(a * n + b)];
  // Square root by eigen-decomposition: works for semi-definite covariances too.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::MatrixXd L = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::vector<EnsembleMember> members;
  members.reserve(static_cast<std::size_t>(spec.size));
  for (int k = 0; k < spec.size; ++k) {
    std::uint64_t state = MixSeed(spec.seed, static_cast<std::uint64_t>(k));
    EnsembleMember m;
    bool ok = false;
    for (int attempt = 0; attempt < 50 && !ok; ++attempt) {
      Eigen::VectorXd z(n);
      for (Eigen::Index i = 0; i < n; ++i) z[i] = Gaussian(state);
      const Eigen::VectorXd x = L * z;
      m.plant = base;
      for (Eigen::Index i = 0; i < n; ++i)
        SetNamedParameter(m.plant, g.names[static_cast<std::size_t>(i)],
                          g.mean[static_cast<std::size_t>(i)] + x[i]);
      ok = m.plant.Validate().empty();
    }
    if (!ok) {
      m.plant = base;
      for (Eigen::Index i = 0; i < n; ++i)
        SetNamedParameter(m.plant, g.names[static_cast<std::size_t>(i)], g.mean[static_cast<std::size_t>(i)]);
    }
    m.noise_seed = MixSeed(state, 1);
    m.control_period = DrawControlPeriod(spec, state);
    m.events = DrawEvents(spec, state);
    m.label = "gaussian " + std::to_string(k);
    members.push_back(std::move(m));
  }
  return members;
}

}  // namespace

std::vector<EnsembleMember> DrawEnsemble(const PlatformParams& base, const EnsembleSpec& spec) {
  if (spec.gaussian.Enabled()) return DrawGaussian(base, spec);
  const auto box = spec.box.Ordered();
  std::vector<EnsembleMember> members;
  members.reserve(static_cast<std::size_t>(spec.size) + (spec.corners ? (std::size_t{1} << box.size()) : 0));
  for (int k = 0; k < spec.size; ++k) {
    std::uint64_t state = MixSeed(spec.seed, static_cast<std::uint64_t>(k));
    EnsembleMember m;
    m.plant = base;
    for (const auto& [p, r] : box)
      for (int w = 0; w < (p->per_wheel ? 2 : 1); ++w) p->set(m.plant, w, Draw(r, state));
    m.noise_seed = MixSeed(state, 1);
    m.control_period = DrawControlPeriod(spec, state);
    m.events = DrawEvents(spec, state);
    m.label = "random " + std::to_string(k);
    members.push_back(std::move(m));
  }
  if (spec.corners) {
    // One bit per range, in the draw order; a per-wheel range is the same
    // on both wheels.
    const int corners = 1 << static_cast<int>(box.size());
    for (int c = 0; c < corners; ++c) {
      EnsembleMember m;
      m.plant = base;
      for (std::size_t bit = 0; bit < box.size(); ++bit) {
        const auto& [p, r] = box[bit];
        for (int w = 0; w < (p->per_wheel ? 2 : 1); ++w) p->set(m.plant, w, (c >> bit) & 1 ? r.hi : r.lo);
      }
      m.noise_seed = MixSeed(spec.seed, 1000000 + static_cast<std::uint64_t>(c));
      // Ts at either end by the corner's parity: each end meets every
      // parameter at both of its ends.
      if (spec.DrawsControlPeriod())
        m.control_period = std::popcount(static_cast<unsigned>(c)) % 2 ? spec.control_period.hi : spec.control_period.lo;
      // Events at the middle of their ranges: corners span the plants.
      if (spec.DrawsLoad()) {
        m.events.load_time = 0.5 * (spec.load_time.lo + spec.load_time.hi);
        m.events.load_fraction = 0.5 * (spec.load_fraction.lo + spec.load_fraction.hi);
      }
      if (spec.DrawsTerrain()) {
        m.events.terrain_time = 0.5 * (spec.terrain_time.lo + spec.terrain_time.hi);
        m.events.terrain_coulomb = 0.5 * (spec.terrain_coulomb.lo + spec.terrain_coulomb.hi);
        m.events.terrain_viscous = 0.5 * (spec.terrain_viscous.lo + spec.terrain_viscous.hi);
      }
      m.label = "corner " + std::to_string(c);
      members.push_back(std::move(m));
    }
  }
  return members;
}

}  // namespace asmc
