#include "core/wire.h"

#include <array>
#include <tuple>
#include <type_traits>

namespace asmc::wire {

// A field added to one of these structs must be added to its Put and Get
// below; the sizes on the x86-64 ABI make the build say so (RunMetrics
// travels by its rows, core/metrics.h, which MetricRowsTest checks). The
// tuples of law and friction-model parameters are written element by element from
// the registries, so a law or a friction model added there needs no edit
// here: their sizes are left out of the checks.
#if defined(__x86_64__) && defined(__GLIBCXX__)
static_assert(sizeof(PlatformParams) - sizeof(PlatformParams::friction_models) == 280,
              "PlatformParams changed: update wire::Put and GetPlatform");
static_assert(sizeof(ControllerConfig) - sizeof(ControllerConfig::laws) == 72,
              "ControllerConfig changed: update PutEvaluationScenario");
static_assert(sizeof(TrajectoryConfig) == 152, "TrajectoryConfig changed: update PutEvaluationScenario");
static_assert(sizeof(EnsembleMember) - sizeof(PlatformParams::friction_models) == 368,
              "EnsembleMember changed: update wire::Put and GetMember");
#endif

namespace {

// Each element of a tuple of plain parameter structs, in order.
template <typename Tuple>
void PutTuple(Writer& w, const Tuple& t) {
  std::apply([&w](const auto&... e) { (w.Put(e), ...); }, t);
}
template <typename Tuple>
void GetTuple(Reader& r, Tuple& t) {
  std::apply([&r](auto&... e) { ((e = r.Get<std::remove_reference_t<decltype(e)>>()), ...); }, t);
}

constexpr std::size_t kMaxCount = std::size_t{1} << 28;

}  // namespace

void Writer::PutString(const std::string& s) {
  Put(static_cast<std::uint64_t>(s.size()));
  bytes_.append(s);
}

void Writer::PutDoubles(const std::vector<double>& v) {
  Put(static_cast<std::uint64_t>(v.size()));
  bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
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

std::vector<double> Reader::GetDoubles() {
  const auto n = Get<std::uint64_t>();
  if (n > kMaxCount) throw std::runtime_error("malformed message: " + std::to_string(n) + " doubles");
  Need(n * sizeof(double));
  std::vector<double> v(n);
  std::memcpy(v.data(), data_.data() + at_, n * sizeof(double));
  at_ += n * sizeof(double);
  return v;
}

void Reader::ExpectEnd() const {
  if (!AtEnd())
    throw std::runtime_error("malformed message: " + std::to_string(data_.size() - at_) + " bytes left over");
}

void Put(Writer& w, const PlatformParams& p) {
  for (double v : {p.r, p.b, p.d, p.m_c, p.m_w, p.I_zzc, p.I_zzw, p.I_yy, p.a}) w.Put(v);
  w.Put(p.F_v), w.Put(p.F_s), w.Put(p.tau_offset), w.Put(p.F_turn);
  w.PutString(p.friction);
  PutTuple(w, p.friction_models);
  w.Put(p.has_base_inertia), w.Put(p.base_h11), w.Put(p.base_h12), w.Put(p.base_mca);
  w.Put(p.contact);
}

PlatformParams GetPlatform(Reader& r) {
  PlatformParams p;
  for (double* v : {&p.r, &p.b, &p.d, &p.m_c, &p.m_w, &p.I_zzc, &p.I_zzw, &p.I_yy, &p.a}) *v = r.Get<double>();
  p.F_v = r.Get<std::array<double, 2>>();
  p.F_s = r.Get<std::array<double, 2>>();
  p.tau_offset = r.Get<std::array<double, 2>>();
  p.F_turn = r.Get<double>();
  p.friction = r.GetString();
  GetTuple(r, p.friction_models);
  p.has_base_inertia = r.Get<bool>();
  p.base_h11 = r.Get<double>(), p.base_h12 = r.Get<double>(), p.base_mca = r.Get<double>();
  p.contact = r.Get<ContactParams>();
  return p;
}

void PutEvaluationScenario(Writer& w, const Scenario& s) {
  const ControllerConfig& c = s.controller;
  w.PutString(c.type);
  w.Put(c.lambda), w.Put(c.switching), w.Put(c.width), w.Put(c.friction_compensation);
  PutTuple(w, c.laws);
  Put(w, s.nominal);
  const TrajectoryConfig& t = s.trajectory;
  w.Put(t.type), w.Put(t.shape);
  w.PutString(t.file);
  w.PutDoubles(t.t), w.PutDoubles(t.x), w.PutDoubles(t.y);
  w.Put(s.simulation), w.Put(s.metrics), w.Put(s.initial);
  // The plant engine's model and the ground (core/contact.h).
  const ContactModel& k = s.contact;
  w.Put(k.engine);
  w.PutString(k.mjcf), w.PutString(k.wheel_joints[0]), w.PutString(k.wheel_joints[1]), w.PutString(k.chassis);
  w.Put(k.timestep);
  w.PutString(k.integrator);
  const TerrainOptions& g = s.terrain;
  w.Put(g.slope), w.Put(g.slope_heading), w.Put(g.bump_height), w.Put(g.bump_spacing), w.Put(g.bump_from),
      w.Put(g.bump_to);
  w.Put(static_cast<std::uint64_t>(g.patches.size()));
  for (const FrictionPatch& p : g.patches) w.Put(p);
}

Scenario GetEvaluationScenario(Reader& r) {
  Scenario s;
  ControllerConfig& c = s.controller;
  c.type = r.GetString();
  c.lambda = r.Get<std::array<double, 2>>();
  c.switching = r.Get<Switching>();
  c.width = r.Get<double>();
  c.friction_compensation = r.Get<bool>();
  GetTuple(r, c.laws);
  s.nominal = GetPlatform(r);
  TrajectoryConfig& t = s.trajectory;
  t.type = r.Get<TrajectoryType>();
  t.shape = r.Get<PeriodicShape>();
  t.file = r.GetString();
  t.t = r.GetDoubles(), t.x = r.GetDoubles(), t.y = r.GetDoubles();
  s.simulation = r.Get<SimOptions>();
  s.metrics = r.Get<MetricsOptions>();
  s.initial = r.Get<InitialState>();
  ContactModel& k = s.contact;
  k.engine = r.Get<PlantEngine>();
  k.mjcf = r.GetString(), k.wheel_joints[0] = r.GetString(), k.wheel_joints[1] = r.GetString(), k.chassis = r.GetString();
  k.timestep = r.Get<double>();
  k.integrator = r.GetString();
  TerrainOptions& g = s.terrain;
  g.slope = r.Get<double>(), g.slope_heading = r.Get<double>(), g.bump_height = r.Get<double>();
  g.bump_spacing = r.Get<double>(), g.bump_from = r.Get<double>(), g.bump_to = r.Get<double>();
  g.patches.resize(static_cast<std::size_t>(r.Get<std::uint64_t>()));
  for (FrictionPatch& p : g.patches) p = r.Get<FrictionPatch>();
  return s;
}

void Put(Writer& w, const EnsembleMember& m) {
  Put(w, m.plant);
  w.Put(m.noise_seed), w.Put(m.control_period), w.Put(m.events);
  w.PutString(m.label);
}

EnsembleMember GetMember(Reader& r) {
  EnsembleMember m;
  m.plant = GetPlatform(r);
  m.noise_seed = r.Get<std::uint64_t>();
  m.control_period = r.Get<double>();
  m.events = r.Get<PlantEvents>();
  m.label = r.GetString();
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
