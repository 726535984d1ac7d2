#include "contact/engine.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/closed_loop.h"
#include "core/format.h"
#include "core/parallel.h"
#include "core/plant_engine.h"

namespace asmc::contact {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kCasterRadius = 0.03;  // [m]
constexpr double kSettle = 0.2;         // [s] at rest before t = 0

// MuJoCo reports through process-wide hooks: a warning goes to stdout and to
// MUJOCO_LOG.TXT in the working directory, an error ends the process. The
// engine checks its warnings itself (an unstable state ends the run as
// diverged) and turns an error into an exception.
void QuietWarning(const char*) {}
void ThrowError(const char* msg) { throw std::runtime_error(std::string("MuJoCo: ") + msg); }

// A string of numbers with the precision MJCF needs.
std::string N(double v) { return FormatNumber(v, 17); }

// MuJoCo's message on one line (its XML errors span several).
std::string OneLine(const char* text) {
  std::string out;
  for (const char* c = text; *c; ++c) {
    const char ch = (*c == '\n' || *c == '\r' || *c == '\t') ? ' ' : *c;
    if (ch == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += ch;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

int IntegratorOf(const std::string& name) {
  if (name == "Euler") return mjINT_EULER;
  if (name == "implicit") return mjINT_IMPLICIT;
  return mjINT_RK4;
}

}  // namespace

std::string PlatformMjcf(const PlatformParams& p, const TerrainOptions& terrain, double timestep,
                         const std::string& integrator) {
  const ContactParams& k = p.contact;
  // The wheel's spin inertia I_yy about its axle: a rigid disc has at most
  // twice its vertical inertia there (MuJoCo refuses A + B < C), so the part
  // beyond 2 I_zzw is the drive's reflected inertia, the hinge's armature.
  const double disc = 2.0 * p.I_zzw;
  const double spin = std::min(p.I_yy, disc), armature = std::max(0.0, p.I_yy - disc);
  // The chassis's roll and pitch inertias, which the reduced model lacks:
  // those of a slab whose yaw inertia is I_zzc.
  const double tilt = 0.6 * p.I_zzc;
  auto friction = [](double mu, double rolling) {
    return N(std::max(mu, 1e-5)) + " 0.0001 " + N(std::max(rolling, 1e-6));
  };
  const std::string tyre_condim = k.rolling_friction > 0.0 ? "6" : "3";
  const std::string solref = N(k.solref_time) + " " + N(k.solref_damping);
  const std::string solimp = N(k.solimp_min) + " " + N(k.solimp_max) + " " + N(k.solimp_width);
  const double caster_z = kCasterRadius + k.caster_clearance - p.r;
  std::ostringstream x;
  x << "<mujoco model=\"asmc-platform\">\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << N(timestep) << "\" integrator=\"" << integrator << "\" cone=\"elliptic\" gravity=\"0 0 -"
    << N(kGravity) << "\"/>\n"
    << "  <size nconmax=\"200\" njmax=\"1000\"/>\n"
    << "  <worldbody>\n"
    // Elliptic friction cones: MuJoCo's default pyramidal cone softens the
    // normal contact as friction grows (at a tyre friction of 10 the
    // platform sinks and wanders); the elliptic one does not.
    // The ground: the tyres' and casters' priorities make their own friction
    // the contact's (MuJoCo would take the larger of two geoms').
    << "    <geom name=\"ground\" type=\"plane\" size=\"500 500 0.1\" friction=\"1 0.005 0.0001\" solref=\"" << solref
    << "\" solimp=\"" << solimp << "\"/>\n";
  if (terrain.bump_height > 0.0) {
    const double h = terrain.bump_height;
    int i = 0;
    for (double bx = terrain.bump_from; bx <= terrain.bump_to + 1e-9; bx += terrain.bump_spacing, ++i)
      x << "    <geom name=\"bump" << i << "\" type=\"capsule\" fromto=\"" << N(bx) << " -500 " << N(0.5 * h) << " "
        << N(bx) << " 500 " << N(0.5 * h) << "\" size=\"" << N(0.5 * h) << "\" solref=\"" << solref
        << "\" solimp=\"" << solimp << "\"/>\n";
  }
  x << "    <body name=\"chassis\" pos=\"0 0 " << N(p.r) << "\">\n"
    << "      <freejoint name=\"chassis\"/>\n"
    << "      <inertial pos=\"" << N(p.a) << " 0 0\" mass=\"" << N(p.m_c) << "\" diaginertia=\"" << N(tilt) << " "
    << N(tilt) << " " << N(p.I_zzc) << "\"/>\n";
  for (const char* side : {"front", "rear"}) {
    const double cx = std::string(side) == "front" ? k.caster_distance : -k.caster_distance;
    const bool frictionless = k.caster_friction <= 0.0;
    x << "      <geom name=\"caster_" << side << "\" type=\"sphere\" size=\"" << N(kCasterRadius) << "\" pos=\""
      << N(cx) << " 0 " << N(caster_z) << "\" mass=\"0\" priority=\"1\" condim=\"" << (frictionless ? "1" : "3")
      << "\" friction=\"" << friction(k.caster_friction, 0.0) << "\" solref=\"" << solref << "\" solimp=\""
      << solimp << "\"/>\n";
  }
  // Wheel 1 is the right wheel (y = -b): omega_1 - omega_2 > 0 turns left.
  for (int i = 0; i < 2; ++i) {
    const std::string name = "wheel" + std::to_string(i + 1);
    x << "      <body name=\"" << name << "\" pos=\"0 " << N(i == 0 ? -p.b : p.b) << " 0\">\n"
      << "        <joint name=\"" << name << "\" type=\"hinge\" axis=\"0 1 0\" armature=\"" << N(armature)
      << "\"/>\n"
      << "        <inertial pos=\"0 0 0\" mass=\"" << N(p.m_w) << "\" diaginertia=\"" << N(p.I_zzw) << " "
      << N(spin) << " " << N(p.I_zzw) << "\"/>\n"
      << "        <geom name=\"tyre" << (i + 1) << "\" type=\"sphere\" size=\"" << N(p.r)
      << "\" mass=\"0\" priority=\"2\" condim=\"" << tyre_condim << "\" friction=\""
      << friction(k.tyre_friction[static_cast<std::size_t>(i)], k.rolling_friction) << "\" solref=\"" << solref
      << "\" solimp=\"" << solimp << "\"/>\n"
      << "      </body>\n";
  }
  x << "    </body>\n  </worldbody>\n</mujoco>\n";
  return x.str();
}

struct MujocoPlant::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int chassis = -1;            // body
  int chassis_qpos = 0, chassis_dof = 0;
  int wheel_body[2] = {-1, -1};
  int wheel_qpos[2] = {0, 0}, wheel_dof[2] = {0, 0};
  std::vector<int> tyre_geoms[2];
  double r = 0.1;
  std::array<double, 2> tyre_friction{1.0, 1.0};
  const TerrainOptions* terrain = nullptr;
  double gravity[3] = {0.0, 0.0, -kGravity};
  double chassis_mass = 0.0, chassis_inertia[3] = {0.0, 0.0, 0.0};
  bool unstable = false;

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

namespace {

mjModel* LoadFromText(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // 2 MB of names: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "asmc-platform.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot make the model's in-memory file");
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::invalid_argument(std::string("plant.engine: mujoco: the generated model does not load: ") + OneLine(error));
  return m;
}

}  // namespace

MujocoPlant::MujocoPlant(const Scenario& scenario, const PlatformParams& plant, double control_period)
    : impl_(std::make_unique<Impl>()) {
  const ContactModel& model = scenario.contact;
  steps_ = model.StepsPer(control_period);
  const double timestep = control_period / steps_;
  Impl& s = *impl_;
  s.r = plant.r;
  s.tyre_friction = plant.contact.tyre_friction;
  s.terrain = &scenario.terrain;
  if (model.mjcf.empty()) {
    s.m = LoadFromText(PlatformMjcf(plant, scenario.terrain, timestep, model.integrator));
  } else {
    char error[1024] = "";
    s.m = mj_loadXML(model.mjcf.c_str(), nullptr, error, sizeof error);
    if (!s.m) throw std::invalid_argument("plant.mjcf: MuJoCo cannot load '" + model.mjcf + "': " + OneLine(error));
    s.m->opt.timestep = timestep;
    s.m->opt.integrator = IntegratorOf(model.integrator);
  }
  mjModel* m = s.m;
  s.chassis = mj_name2id(m, mjOBJ_BODY, model.chassis.c_str());
  if (s.chassis < 0)
    throw std::invalid_argument("plant.mjcf_chassis: no body '" + model.chassis + "' in " +
                                (model.mjcf.empty() ? std::string("the generated model") : model.mjcf));
  const int free = m->body_jntadr[s.chassis];
  if (free < 0 || m->jnt_type[free] != mjJNT_FREE)
    throw std::invalid_argument("plant.mjcf_chassis: body '" + model.chassis + "' has no free joint (it must be "
                                "the platform's floating base)");
  s.chassis_qpos = m->jnt_qposadr[free];
  s.chassis_dof = m->jnt_dofadr[free];
  for (int i = 0; i < 2; ++i) {
    const std::string& name = model.wheel_joints[static_cast<std::size_t>(i)];
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0)
      throw std::invalid_argument("plant.mjcf_wheels: no joint '" + name + "' in " +
                                  (model.mjcf.empty() ? std::string("the generated model") : model.mjcf));
    if (m->jnt_type[j] != mjJNT_HINGE)
      throw std::invalid_argument("plant.mjcf_wheels: joint '" + name + "' is not a hinge");
    s.wheel_qpos[i] = m->jnt_qposadr[j];
    s.wheel_dof[i] = m->jnt_dofadr[j];
    s.wheel_body[i] = m->jnt_bodyid[j];
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == s.wheel_body[i] && m->geom_contype[g] != 0) s.tyre_geoms[i].push_back(g);
    if (s.tyre_geoms[i].empty())
      throw std::invalid_argument("plant.mjcf_wheels: joint '" + name + "' moves no body with a colliding geom (a tyre)");
  }
  // The slope tilts gravity: the pose stays in the ground's own plane.
  const double th = scenario.terrain.slope * kDeg, psi = scenario.terrain.slope_heading * kDeg;
  s.gravity[0] = -kGravity * std::sin(th) * std::cos(psi);
  s.gravity[1] = -kGravity * std::sin(th) * std::sin(psi);
  s.gravity[2] = -kGravity * std::cos(th);
  s.chassis_mass = m->body_mass[s.chassis];
  for (int j = 0; j < 3; ++j) s.chassis_inertia[j] = m->body_inertia[3 * s.chassis + j];
  s.d = mj_makeData(m);
  if (!s.d) throw std::runtime_error("MuJoCo: out of memory for the model's data");
  for (int i = 0; i < 2; ++i) static_load_[i] = StaticWheelLoad(plant, i);
  normal_gain_ = -std::expm1(-control_period / 0.02);
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::Reset(const InitialState& initial) {
  Impl& s = *impl_;
  mjModel* m = s.m;
  mjData* d = s.d;
  mj_resetData(m, d);
  // Settle on flat ground: the chassis finds its height and tilt.
  m->opt.gravity[0] = 0.0, m->opt.gravity[1] = 0.0, m->opt.gravity[2] = -kGravity;
  const int settle = static_cast<int>(std::lround(kSettle / m->opt.timestep));
  for (int k = 0; k < settle; ++k) mj_step(m, d);
  // Then the pose and speeds asked for, keeping the settled height and tilt.
  double* q = d->qpos + s.chassis_qpos;
  // The settled attitude's roll and pitch composed with the initial yaw,
  // the settle's own (tiny) yaw removed first.
  mjtNum yaw[4] = {std::cos(0.5 * initial.phi), 0.0, 0.0, std::sin(0.5 * initial.phi)};
  mjtNum settled[4] = {q[3], q[4], q[5], q[6]}, out[4];
  const double settled_yaw = std::atan2(2.0 * (settled[0] * settled[3] + settled[1] * settled[2]),
                                        1.0 - 2.0 * (settled[2] * settled[2] + settled[3] * settled[3]));
  mjtNum unyaw[4] = {std::cos(-0.5 * settled_yaw), 0.0, 0.0, std::sin(-0.5 * settled_yaw)}, level[4];
  mju_mulQuat(level, unyaw, settled);
  mju_mulQuat(out, yaw, level);
  mju_normalize4(out);
  for (int j = 0; j < 4; ++j) q[3 + j] = out[j];
  // P0 where asked: the body origin of a generated model is P0; for a user's
  // model, the offset of the wheel centres' midpoint from the body origin.
  mj_kinematics(m, d);
  double mid[2] = {0.5 * (d->xpos[3 * s.wheel_body[0]] + d->xpos[3 * s.wheel_body[1]]),
                   0.5 * (d->xpos[3 * s.wheel_body[0] + 1] + d->xpos[3 * s.wheel_body[1] + 1])};
  q[0] += initial.x - mid[0];
  q[1] += initial.y - mid[1];
  for (int i = 0; i < 2; ++i) d->qpos[s.wheel_qpos[i]] = 0.0;
  mju_zero(d->qvel, m->nv);
  mju_zero(d->qacc_warmstart, m->nv);
  const double v = 0.5 * s.r * (initial.omega[0] + initial.omega[1]);
  const double w = s.r / (2.0 * std::max(1e-9, 0.5 * std::hypot(d->xpos[3 * s.wheel_body[0]] - d->xpos[3 * s.wheel_body[1]],
                                                                 d->xpos[3 * s.wheel_body[0] + 1] - d->xpos[3 * s.wheel_body[1] + 1]))) *
                   (initial.omega[0] - initial.omega[1]);
  double* u = d->qvel + s.chassis_dof;
  u[0] = v * std::cos(initial.phi), u[1] = v * std::sin(initial.phi), u[2] = 0.0;
  u[3] = 0.0, u[4] = 0.0, u[5] = w;  // the angular velocity in the body's frame
  for (int i = 0; i < 2; ++i) d->qvel[s.wheel_dof[i]] = initial.omega[i];
  d->time = 0.0;
  for (int j = 0; j < 3; ++j) m->opt.gravity[j] = s.gravity[j];
  s.unstable = false;
  phi_ = initial.phi;
  mj_forward(m, d);
  Sense(true);
}

void MujocoPlant::Advance(const double tau[2], const WheelModel<double>& friction) {
  Impl& s = *impl_;
  mjModel* m = s.m;
  mjData* d = s.d;
  const bool turn = friction.has_turn;
  for (int k = 0; k < steps_; ++k) {
    const double w[2] = {d->qvel[s.wheel_dof[0]], d->qvel[s.wheel_dof[1]]};
    double f[2] = {0.0, 0.0};
    VisitFriction(friction.friction, [&](const auto& model) {
      for (int i = 0; i < 2; ++i) f[i] = FrictionTorqueWith(friction, model, i, w[i]);
      if (turn) {
        const double t = TurnResistance(friction, model, w[0] - w[1]);
        f[0] += t, f[1] -= t;
      }
    });
    for (int i = 0; i < 2; ++i) d->qfrc_applied[s.wheel_dof[i]] = tau[i] - f[i];
    mj_step(m, d);
    if (d->warning[mjWARN_BADQACC].number > 0) {
      s.unstable = true;
      break;
    }
  }
  Sense(false);
}

void MujocoPlant::Sense(bool reset) {
  Impl& s = *impl_;
  const mjModel* m = s.m;
  mjData* d = s.d;
  // The chassis's forward axis in the world: the first column of its frame.
  const double* R = d->xmat + 9 * s.chassis;
  const double fwd[2] = {R[0], R[3]};
  for (int i = 0; i < 2; ++i) {
    WheelContact& c = contact_[i];
    c.normal_now = 0.0;
    for (int k = 0; k < d->ncon; ++k) {
      const mjContact& con = d->contact[k];
      bool mine = false;
      for (int g : s.tyre_geoms[i]) mine = mine || con.geom1 == g || con.geom2 == g;
      if (!mine) continue;
      mjtNum f[6];
      mj_contactForce(m, d, k, f);
      c.normal_now += f[0];
    }
    c.normal = reset ? c.normal_now : c.normal + normal_gain_ * (c.normal_now - c.normal);
    mjtNum vel[6];
    mj_objectVelocity(m, d, mjOBJ_BODY, s.wheel_body[i], vel, 0);
    const double v = vel[3] * fwd[0] + vel[4] * fwd[1];
    const double rw = s.r * d->qvel[s.wheel_dof[i]];
    c.slip = (rw - v) / std::max({std::abs(rw), std::abs(v), 1e-3});
    // A friction patch where the tyre stands sets its friction for the next
    // period (a generated model's tyres only).
    const double* p = d->xpos + 3 * s.wheel_body[i];
    c.friction = s.terrain->FrictionAt(p[0], p[1], s.tyre_friction[static_cast<std::size_t>(i)]);
    if (!s.terrain->patches.empty())
      for (int g : s.tyre_geoms[i]) s.m->geom_friction[3 * g] = std::max(c.friction, 1e-5);
  }
}

void MujocoPlant::Read(double x[kStateSize]) const {
  const Impl& s = *impl_;
  const mjData* d = s.d;
  if (s.unstable) {
    for (int j = 0; j < kStateSize; ++j) x[j] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double* a = d->xpos + 3 * s.wheel_body[0];
  const double* b = d->xpos + 3 * s.wheel_body[1];
  x[kX] = 0.5 * (a[0] + b[0]);
  x[kY] = 0.5 * (a[1] + b[1]);
  const double* R = d->xmat + 9 * s.chassis;
  const double yaw = std::atan2(R[3], R[0]);
  // Unwrapped: the heading moves on from the last one.
  phi_ += std::remainder(yaw - phi_, 2.0 * std::numbers::pi);
  x[kPhi] = phi_;
  x[kTheta1] = d->qpos[s.wheel_qpos[0]];
  x[kTheta2] = d->qpos[s.wheel_qpos[1]];
  x[kOmega1] = d->qvel[s.wheel_dof[0]];
  x[kOmega2] = d->qvel[s.wheel_dof[1]];
}

void MujocoPlant::ScaleLoad(double scale) {
  Impl& s = *impl_;
  s.m->body_mass[s.chassis] = s.chassis_mass * scale;
  for (int j = 0; j < 3; ++j) s.m->body_inertia[3 * s.chassis + j] = s.chassis_inertia[j] * scale;
  // mj_setConst recomputes the masses' derived constants at qpos0 and leaves
  // the data there: the state is kept and put back.
  const std::vector<mjtNum> qpos(s.d->qpos, s.d->qpos + s.m->nq), qvel(s.d->qvel, s.d->qvel + s.m->nv),
      warm(s.d->qacc_warmstart, s.d->qacc_warmstart + s.m->nv);
  const mjtNum time = s.d->time;
  mj_setConst(s.m, s.d);
  std::copy(qpos.begin(), qpos.end(), s.d->qpos);
  std::copy(qvel.begin(), qvel.end(), s.d->qvel);
  std::copy(warm.begin(), warm.end(), s.d->qacc_warmstart);
  s.d->time = time;
  mj_forward(s.m, s.d);
}

void MujocoPlant::Position(double p[3]) const {
  const Impl& s = *impl_;
  for (int j = 0; j < 3; ++j) p[j] = 0.5 * (s.d->xpos[3 * s.wheel_body[0] + j] + s.d->xpos[3 * s.wheel_body[1] + j]);
}

namespace {

/// One run on MuJoCo: the closed loop of core/closed_loop.h with the
/// MuJoCo plant integrating each period.
RunResult RunOne(const Scenario& scenario, const PlatformParams& plant, const SimOptions& sim,
                 std::vector<LogRow>* log, std::vector<ContactRow>* contact_log, const ProgressHook* progress,
                 const std::atomic<bool>* stop) {
  if (std::string msg = sim.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
  if (std::string msg = scenario.metrics.Validate(); !msg.empty()) throw std::invalid_argument("metrics." + msg);
  if (std::string msg = scenario.initial.Validate(); !msg.empty()) throw std::invalid_argument("initial." + msg);
  const auto controller = MakeController(scenario.controller, scenario.nominal);
  const auto trajectory = MakeTrajectory(scenario.trajectory);
  const LoopConfig config = LoopConfig::Make(controller->model(), controller->law(), sim, scenario.metrics,
                                             scenario.initial);
  const LoopTiming<double> timing = MakeTiming(config, sim.control_period, sim.duration, sim.substeps, sim.events);
  const WheelModel<double> before = MakeWheelModel(plant);
  const WheelModel<double> after = MakeWheelModel(AfterEvents(plant, sim.events));
  const double load_scale = 1.0 + sim.events.load_fraction;
  MujocoPlant engine(scenario, plant, sim.control_period);
  engine.Reset(scenario.initial);
  const long n_steps = static_cast<long>(timing.steps);
  if (log) log->clear(), log->reserve(static_cast<std::size_t>(n_steps));
  if (contact_log) contact_log->clear(), contact_log->reserve(static_cast<std::size_t>(n_steps));
  RunResult result;
  double traction = 0.0;
  VisitLaw(controller->law(), [&](const auto& law) {
    using L = std::remove_cvref_t<decltype(law)>;
    LoopState<double, L> st;
    ResetLoop(config, law, st);
    engine.Read(st.x);
    bool diverged = false, loaded = false;
    std::string reason;
    double divergence_error = sim.divergence_bound;
    StepTrace<double> trace;
    for (long n = 0; n < n_steps; ++n) {
      if (progress && n % kProgressSteps == 0) (*progress)(n, n_steps);
      if (stop && n % 1024 == 0 && stop->load(std::memory_order_relaxed)) throw Stopped();
      const double t = static_cast<double>(n) * timing.ts;
      const ReferencePoint ref = trajectory->Eval(t);
      double applied[2] = {0.0, 0.0};
      const StepOutcome<double> out = ClosedLoopStepWith(
          config, law, timing, sim.noise.seed, ref, t, true, st, &trace,
          [&](const double tau[2], double, double, double time) {
            if (!loaded && time >= timing.load_time) {
              engine.ScaleLoad(load_scale);
              loaded = true;
            }
            engine.Advance(tau, time >= timing.terrain_time ? after : before);
            engine.Read(st.x);
            applied[0] = tau[0], applied[1] = tau[1];
          });
      if (out.bad_output || out.beyond) {
        diverged = true;
        if (!out.bad_output) divergence_error = out.error;
        reason = DivergenceReason(out.bad_output, out.beyond, t);
        break;
      }
      for (int i = 0; i < 2; ++i) {
        const WheelContact& c = engine.Contact(i);
        // A tyre in the air carries no traction and asks for none.
        if (c.normal < 0.1 * engine.StaticLoad(i)) continue;
        const double capacity = plant.r * c.friction * c.normal;
        const double share = capacity > 0.0 ? std::abs(applied[i]) / capacity
                                            : (applied[i] != 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
        traction = std::max(traction, share);
      }
      if (log) {
        const auto& m = trace.measured;
        log->push_back({t, m[0], m[1], m[2], m[3], m[4], m[5], m[6], trace.tau[0], trace.tau[1], ref.p[0],
                        ref.p[1], trace.e[0], trace.e[1], trace.s[0], trace.s[1], trace.k[0], trace.k[1]});
      }
      if (contact_log)
        contact_log->push_back(
            {{trace.e_true[0], trace.e_true[1]}, {engine.Contact(0).slip, engine.Contact(1).slip}, trace.drift});
      if (out.bad_state) {
        diverged = true;
        reason = DivergenceReason(false, false, t);
        break;
      }
    }
    result.metrics = FinishMetrics(config.metrics, timing.clock, st.metrics, n_steps, diverged, reason,
                                   divergence_error);
    result.metrics.layer_slope = LayerSlope(config.model, law, before, timing.ts);
    result.metrics.traction_peak = traction;
    for (int j = 0; j < kStateSize; ++j) result.final_state[j] = st.x[j];
  });
  return result;
}

RunResult Run(const Scenario& scenario, const PlatformParams& plant, std::uint64_t noise_seed,
              std::vector<LogRow>* log, std::vector<ContactRow>* contact_log, const PlantEvents* events,
              const ProgressHook* progress) {
  SimOptions sim = scenario.simulation;
  if (noise_seed != 0) sim.noise.seed = noise_seed;
  if (events && events->Any()) sim.events = *events;
  return RunOne(scenario, plant, sim, log, contact_log, progress, nullptr);
}

std::vector<RunMetrics> Evaluate(const Scenario& scenario, const std::vector<EnsembleMember>& members, int threads,
                                 const RunContext& context) {
  std::vector<RunMetrics> results(members.size());
  // One model and data per member, each member on one thread: the results
  // do not depend on the thread count.
  ParallelFor(static_cast<int>(members.size()), threads, [&](int i) {
    context.ThrowIfStopped();
    const EnsembleMember& m = members[static_cast<std::size_t>(i)];
    SimOptions sim = scenario.simulation;
    sim.noise.seed = m.noise_seed;
    if (m.control_period > 0.0) sim.control_period = m.control_period;
    if (m.events.Any()) sim.events = m.events;
    results[static_cast<std::size_t>(i)] = RunOne(scenario, m.plant, sim, nullptr, nullptr, nullptr, context.stop).metrics;
  });
  context.ThrowIfStopped();
  return results;
}

/// The MuJoCo plant for a loop of the caller's own (the real-time plant).
class MujocoStepper final : public PlantStepper {
 public:
  MujocoStepper(const Scenario& scenario, double control_period)
      : scenario_(scenario), plant_(scenario_, scenario_.plant, control_period) {
    plant_.Reset(scenario_.initial);
  }
  void Read(double x[kStateSize]) const override { plant_.Read(x); }
  void Advance(const double tau[2], const WheelModel<double>& friction) override { plant_.Advance(tau, friction); }
  void ScaleLoad(double scale) override { plant_.ScaleLoad(scale); }

 private:
  Scenario scenario_;  // the plant keeps a pointer to its terrain
  MujocoPlant plant_;
};

std::unique_ptr<PlantStepper> Stepper(const Scenario& scenario, double control_period) {
  return std::make_unique<MujocoStepper>(scenario, control_period);
}

void Check(const Scenario& scenario) {
  if (scenario.ensemble.DrawsControlPeriod() && scenario.contact.timestep != 0.0)
    throw std::invalid_argument(
        "plant.mujoco.timestep: a drawn control period (ensemble.control_period) needs timestep 0, the largest whole "
        "fraction at most 0.5 ms of each member's period");
  MujocoPlant engine(scenario, scenario.plant, scenario.simulation.control_period);
}

}  // namespace

void RegisterEngines() {
  static std::atomic<bool> done{false};
  if (done.exchange(true)) return;
  mju_user_warning = QuietWarning;
  mju_user_error = ThrowError;
  RegisterPlantEngine(PlantEngine::kMujoco, PlantEngineImpl{Check, Run, Evaluate, Stepper});
}

bool HaveMujoco() { return true; }
std::string MujocoVersion() { return mj_versionString(); }

}  // namespace asmc::contact
