#include "cli/cluster.h"

#include <dlfcn.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "cli/cleanup.h"
#include "cli/mpi_transport.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/scenario.h"
#include "core/wire.h"

namespace asmc::app::cluster {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTagRequest = 11;
constexpr int kTagReply = 12;
constexpr std::uint32_t kRequestMagic = 0x51434d41;  // "AMCQ"
constexpr std::uint32_t kReplyMagic = 0x52434d41;    // "AMCR"
enum Kind : std::uint32_t { kStop = 0, kEvaluate = 1, kEcho = 2 };
enum Status : std::uint32_t { kOk = 0, kBadInput = 1, kFailed = 2 };

struct RequestHeader {
  std::uint32_t magic = kRequestMagic;
  std::uint32_t kind = kEvaluate;
  std::uint64_t evaluation = 0;
  std::int32_t threads = 0;
  std::int32_t with_members = 0;  ///< the members follow; else the rank keeps its last ones
  std::int64_t echo_bytes = 0;    ///< kEcho: the size of the answer
};

struct ReplyHeader {
  std::uint32_t magic = kReplyMagic;
  std::uint32_t status = kOk;
  std::uint64_t evaluation = 0;
  double seconds = 0.0;  ///< the rank's time on its share
  std::int32_t lane_members = 0, scalar_members = 0, groups = 0, count = 0;
};

struct State {
  const AsmcTransport* mpi = nullptr;
  int rank = 0, size = 1, local_size = 1;
  double fixed_timeout = 0.0;  ///< ASMC_RANK_TIMEOUT [s]; 0: 10 x rank 0's own time, at least 60 s
  bool failed = false;         ///< a rank failed: Finish aborts the job
  bool launched = false;       ///< an MPI launcher started this process
  std::uint64_t evaluation = 0;
  std::vector<std::uint64_t> members_sent;  ///< per rank: fingerprint of the members it holds
  std::vector<bool> holds_members;
  std::mutex mutex;
  // Statistics for ASMC_MPI_STATS.
  std::vector<double> request_bytes, reply_bytes;
  double member_steps = 0.0, evaluation_seconds = 0.0;
  std::vector<double> rank_seconds;  ///< per rank: time on its shares
  long first_request_bytes = 0;
};
State g;

const char* Env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

/// The rank and size a launcher gives in the environment (-1 when unknown).
void LaunchedAs(bool* launched, int* rank, int* size) {
  *launched = false, *rank = -1, *size = -1;
  auto num = [](const char* name) { return Env(name) ? std::atoi(Env(name)) : -1; };
  if (Env("OMPI_COMM_WORLD_SIZE")) {
    *launched = true, *size = num("OMPI_COMM_WORLD_SIZE"), *rank = num("OMPI_COMM_WORLD_RANK");
  } else if (Env("PMI_SIZE")) {
    *launched = true, *size = num("PMI_SIZE"), *rank = num("PMI_RANK");
  } else if (Env("PMIX_RANK")) {
    *launched = true, *rank = num("PMIX_RANK"), *size = Env("SLURM_NTASKS") ? num("SLURM_NTASKS") : -1;
  }
}

/// Waits politely: spins for a while after work, then sleeps in short naps,
/// so that an idle rank does not take a core from the threads beside it.
class Backoff {
 public:
  void Pause() {
    if (Clock::now() - start_ < std::chrono::milliseconds(2))
      sched_yield();
    else
      std::this_thread::sleep_for(std::chrono::microseconds(100));
  }

 private:
  Clock::time_point start_ = Clock::now();
};

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

std::string Text(double v, int digits = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// Sends every message and waits until each is out, or throws at the deadline.
void SendAll(const std::vector<std::pair<int, const std::string*>>& sends, int tag, double timeout,
             const std::string& doing) {
  std::vector<int> handles;
  for (const auto& [dest, bytes] : sends) {
    const int h = g.mpi->isend(bytes->data(), static_cast<long>(bytes->size()), dest, tag);
    if (h < 0) throw RankFailure("MPI: could not send to rank " + std::to_string(dest) + " " + doing);
    handles.push_back(h);
  }
  const auto start = Clock::now();
  Backoff backoff;
  for (std::size_t i = 0; i < handles.size(); ++i) {
    for (;;) {
      const int done = g.mpi->test_send(handles[i]);
      if (done < 0) throw RankFailure("MPI: sending to rank " + std::to_string(sends[i].first) + " failed " + doing);
      if (done) break;
      if (Seconds(start) > timeout)
        throw RankFailure("MPI rank " + std::to_string(sends[i].first) + " took no message within " +
                          Text(timeout) + " s " + doing + ": it hangs or died");
      backoff.Pause();
    }
  }
}

std::string Receive(int source, int tag, int* from) {
  long bytes = 0;
  const int found = g.mpi->iprobe(source, tag, from, &bytes);
  if (found <= 0) return found < 0 ? std::string("\x01") : std::string();
  std::string buffer(static_cast<std::size_t>(bytes), '\0');
  if (g.mpi->recv(buffer.data(), bytes, *from, tag) != 0) return std::string("\x01");
  return buffer;
}

std::string RankList(const std::vector<int>& ranks) {
  std::string out;
  for (int r : ranks) out += (out.empty() ? "" : ", ") + std::to_string(r);
  return out;
}

std::vector<RunMetrics> Distribute(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                   int threads, EnsemblePath* path) {
  std::lock_guard<std::mutex> lock(g.mutex);
  const std::uint64_t evaluation = ++g.evaluation;
  const int n = static_cast<int>(members.size());
  if (path) *path = EnsemblePath{};
  // Longest runs first, dealt round-robin: every rank gets a like share of
  // the steps. Where a member runs never changes its metrics.
  auto steps_of = [&](const EnsembleMember& m) {
    const double ts = m.control_period > 0.0 ? m.control_period : scenario.simulation.control_period;
    return std::lround(scenario.simulation.duration / ts);
  };
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return steps_of(members[static_cast<std::size_t>(a)]) > steps_of(members[static_cast<std::size_t>(b)]);
  });
  std::vector<std::vector<int>> share(static_cast<std::size_t>(g.size));
  for (int k = 0; k < n; ++k) share[static_cast<std::size_t>(k % g.size)].push_back(order[static_cast<std::size_t>(k)]);

  wire::Writer sw;
  wire::PutEvaluationScenario(sw, scenario);
  const std::string scenario_bytes = sw.Take();
  std::vector<std::string> requests(static_cast<std::size_t>(g.size));
  std::vector<std::pair<int, const std::string*>> sends;
  for (int r = 1; r < g.size; ++r) {
    wire::Writer mw;
    mw.Put(static_cast<std::uint64_t>(share[static_cast<std::size_t>(r)].size()));
    for (int i : share[static_cast<std::size_t>(r)]) wire::Put(mw, members[static_cast<std::size_t>(i)]);
    const std::uint64_t fp = wire::Fingerprint(mw.bytes());
    RequestHeader h;
    h.evaluation = evaluation;
    h.threads = threads;
    h.with_members = !g.holds_members[static_cast<std::size_t>(r)] || g.members_sent[static_cast<std::size_t>(r)] != fp;
    wire::Writer w;
    w.Put(h);
    std::string& req = requests[static_cast<std::size_t>(r)];
    req = w.Take() + scenario_bytes;
    if (h.with_members) req += mw.bytes();
    g.members_sent[static_cast<std::size_t>(r)] = fp;
    g.holds_members[static_cast<std::size_t>(r)] = true;
    if (g.request_bytes.empty() && r == 1) g.first_request_bytes = static_cast<long>(req.size());
    g.request_bytes.push_back(static_cast<double>(req.size()));
    sends.emplace_back(r, &req);
  }
  const auto start = Clock::now();
  const std::string doing = "in evaluation " + std::to_string(evaluation);
  std::vector<int> pending;
  for (int r = 1; r < g.size; ++r) pending.push_back(r);
  auto note = [&] {
    SetSignalNote("during evaluation " + std::to_string(evaluation) + " (" + std::to_string(n) + " members on " +
                  std::to_string(g.size) + " MPI ranks), which " + (pending.size() == 1 ? "rank " : "ranks ") +
                  RankList(pending) + " had not answered yet" +
                  "; a rank the launcher reports dead ended the job. The checkpoint keeps the evaluations it "
                  "recorded before (resume with --resume)");
  };
  note();

  // Start the sends (small messages go out at once; a rank that is not
  // listening is found at the wait below), then run rank 0's share.
  std::vector<int> handles;
  for (const auto& [dest, bytes] : sends) {
    const int hnd = g.mpi->isend(bytes->data(), static_cast<long>(bytes->size()), dest, kTagRequest);
    if (hnd < 0) {
      g.failed = true;
      throw RankFailure("MPI: could not send " + doing + " to rank " + std::to_string(dest));
    }
    handles.push_back(hnd);
  }
  std::vector<RunMetrics> results(members.size());
  std::exception_ptr own_error;
  double own_seconds = 0.0;
  {
    std::vector<EnsembleMember> mine;
    for (int i : share[0]) mine.push_back(members[static_cast<std::size_t>(i)]);
    EnsemblePath own_path;
    const auto own_start = Clock::now();
    try {
      std::vector<RunMetrics> part =
          EvaluateEnsembleHere(scenario, mine, threads > 0 ? threads : DefaultThreads(), &own_path);
      for (std::size_t k = 0; k < share[0].size(); ++k)
        results[static_cast<std::size_t>(share[0][k])] = std::move(part[k]);
    } catch (...) {
      own_error = std::current_exception();
    }
    own_seconds = Seconds(own_start);
    g.rank_seconds[0] += own_seconds;
    if (path) *path = own_path;
  }

  // Collect every answer, also after an error of rank 0's own, so that the
  // next evaluation starts clean.
  const double timeout = g.fixed_timeout > 0.0 ? g.fixed_timeout : std::max(60.0, 10.0 * own_seconds);
  std::string bad_input;
  Backoff backoff;
  while (!pending.empty()) {
    int from = -1;
    const std::string reply = Receive(-1, kTagReply, &from);
    if (reply == "\x01") {
      g.failed = true;
      throw RankFailure("MPI: receiving " + doing + " failed");
    }
    if (reply.empty()) {
      if (Seconds(start) > timeout) {
        g.failed = true;
        const int r = pending.front();
        throw RankFailure("MPI rank " + std::to_string(r) + " of " + std::to_string(g.size) +
                          " gave no answer within " + Text(timeout) + " s to evaluation " +
                          std::to_string(evaluation) + " (its " +
                          std::to_string(share[static_cast<std::size_t>(r)].size()) + " of " + std::to_string(n) +
                          " members; rank 0 ran its " + std::to_string(share[0].size()) + " in " +
                          Text(own_seconds) + " s): it hangs or died; the job ends, and the checkpoint keeps the "
                          "evaluations it recorded before (resume with --resume)");
      }
      backoff.Pause();
      continue;
    }
    try {
      wire::Reader rd(reply);
      const auto h = rd.Get<ReplyHeader>();
      if (h.magic != kReplyMagic || h.evaluation != evaluation)
        throw std::runtime_error("an answer to evaluation " + std::to_string(h.evaluation));
      const auto& mine = share[static_cast<std::size_t>(from)];
      if (h.status == kBadInput) {
        bad_input = rd.GetString();
      } else if (h.status != kOk) {
        g.failed = true;
        throw RankFailure("MPI rank " + std::to_string(from) + " failed " + doing + ": " + rd.GetString());
      } else {
        if (h.count != static_cast<std::int32_t>(mine.size()))
          throw std::runtime_error(std::to_string(h.count) + " results for " + std::to_string(mine.size()) +
                                   " members");
        for (int i : mine) results[static_cast<std::size_t>(i)] = wire::GetMetrics(rd);
        rd.ExpectEnd();
        g.rank_seconds[static_cast<std::size_t>(from)] += h.seconds;
        if (path) {
          path->lane_members += h.lane_members, path->scalar_members += h.scalar_members;
          path->groups = std::max(path->groups, h.groups);
        }
      }
      g.reply_bytes.push_back(static_cast<double>(reply.size()));
    } catch (const RankFailure&) {
      throw;
    } catch (const std::exception& e) {
      g.failed = true;
      throw InternalError("MPI: rank " + std::to_string(from) + " answered " + doing + " with " + e.what());
    }
    pending.erase(std::find(pending.begin(), pending.end(), from));
    if (!pending.empty()) note();
  }
  for (std::size_t i = 0; i < handles.size(); ++i)
    while (g.mpi->test_send(handles[i]) == 0) backoff.Pause();
  SetSignalNote("after evaluation " + std::to_string(evaluation) + " (on " + std::to_string(g.size) +
                " MPI ranks); the checkpoint keeps the evaluations it recorded (resume with --resume)");
  if (own_error) std::rethrow_exception(own_error);
  if (!bad_input.empty()) throw std::invalid_argument(bad_input);
  g.evaluation_seconds += Seconds(start);
  for (const RunMetrics& m : results) g.member_steps += static_cast<double>(m.steps);
  return results;
}

std::string Answer(const RequestHeader& h, wire::Reader& rd, std::vector<EnsembleMember>& members) {
  ReplyHeader out;
  out.evaluation = h.evaluation;
  wire::Writer body;
  const auto start = Clock::now();
  try {
    const Scenario scenario = wire::GetEvaluationScenario(rd);
    if (h.with_members) {
      const auto count = rd.Get<std::uint64_t>();
      members.clear();
      for (std::uint64_t i = 0; i < count; ++i) members.push_back(wire::GetMember(rd));
    }
    rd.ExpectEnd();
    EnsemblePath path;
    const std::vector<RunMetrics> runs =
        EvaluateEnsembleHere(scenario, members, h.threads > 0 ? h.threads : DefaultThreads(), &path);
    out.lane_members = path.lane_members, out.scalar_members = path.scalar_members, out.groups = path.groups;
    out.count = static_cast<std::int32_t>(runs.size());
    for (const RunMetrics& m : runs) wire::Put(body, m);
  } catch (const std::invalid_argument& e) {
    out.status = kBadInput;
    body = wire::Writer{};
    body.PutString(e.what());
  } catch (const std::exception& e) {
    out.status = kFailed;
    body = wire::Writer{};
    body.PutString(e.what());
  }
  out.seconds = Seconds(start);
  wire::Writer w;
  w.Put(out);
  return w.Take() + body.bytes();
}

/// Round trips of an evaluation's sizes with no work: the time of one exchange.
std::vector<double> EchoTimes(long request_bytes, long reply_bytes, int rounds) {
  std::vector<double> times;
  RequestHeader h;
  h.kind = kEcho;
  h.echo_bytes = reply_bytes;
  wire::Writer w;
  w.Put(h);
  std::string req = w.Take();
  req.resize(static_cast<std::size_t>(std::max<long>(request_bytes, static_cast<long>(req.size()))), '\0');
  for (int round = 0; round < rounds; ++round) {
    const auto start = Clock::now();
    std::vector<std::pair<int, const std::string*>> sends;
    for (int r = 1; r < g.size; ++r) sends.emplace_back(r, &req);
    SendAll(sends, kTagRequest, 30.0, "in the exchange timing");
    int answered = 0;
    Backoff backoff;
    while (answered < g.size - 1) {
      int from = -1;
      const std::string reply = Receive(-1, kTagReply, &from);
      if (reply.empty()) {
        if (Seconds(start) > 30.0) throw RankFailure("MPI: no answer in the exchange timing");
        backoff.Pause();
        continue;
      }
      ++answered;
    }
    times.push_back(Seconds(start));
  }
  return times;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void WriteStats(const char* file) {
  const long req = static_cast<long>(Median(g.request_bytes));
  const long rep = static_cast<long>(Median(g.reply_bytes));
  std::vector<double> times = EchoTimes(req, rep, 200);
  std::sort(times.begin(), times.end());
  std::ofstream out(file);
  out << "{\n  \"ranks\": " << g.size << ",\n  \"evaluations\": " << g.evaluation
      << ",\n  \"first_request_bytes_per_rank\": " << g.first_request_bytes
      << ",\n  \"request_bytes_per_rank\": " << req << ",\n  \"reply_bytes_per_rank\": " << rep
      << ",\n  \"exchange_seconds_median\": " << Median(times)
      << ",\n  \"exchange_seconds_p90\": " << times[times.size() * 9 / 10]
      << ",\n  \"member_steps\": " << g.member_steps << ",\n  \"evaluation_seconds\": " << g.evaluation_seconds
      << ",\n  \"rank_seconds\": [";
  for (std::size_t r = 0; r < g.rank_seconds.size(); ++r) out << (r ? ", " : "") << g.rank_seconds[r];
  out << "],\n  \"member_steps_per_second\": "
      << (g.evaluation_seconds > 0 ? g.member_steps / g.evaluation_seconds : 0.0) << ",\n  \"mpi\": \""
      << g.mpi->library_version() << "\"\n}\n";
}

}  // namespace

int Start() {
  bool launched = false;
  int env_rank = -1, env_size = -1;
  LaunchedAs(&launched, &env_rank, &env_size);
  g.launched = launched;
  if (!launched || env_size == 1) return 0;
  const bool speaks = env_rank <= 0;  // only rank 0 prints why the job cannot start
  if (const char* t = Env("ASMC_RANK_TIMEOUT")) {
    char* end = nullptr;
    const double v = std::strtod(t, &end);
    if (end == t || *end != '\0' || !(v > 0.0) || !std::isfinite(v)) {
      if (speaks)
        std::cerr << "asmc: error: ASMC_RANK_TIMEOUT: seconds a rank may take to answer, a number > 0 (got '" << t
                  << "')\n";
      return 2;
    }
    g.fixed_timeout = v;
  }
#ifndef ASMC_MPI_MODULE
  if (speaks)
    std::cerr << "asmc: error: started by an MPI launcher, but this asmc is built without MPI (install "
                 "libopenmpi-dev and rebuild, ASMC_WITH_MPI=ON); run it without mpirun\n";
  return 2;
#else
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::string tried;
  void* module = nullptr;
  for (const std::filesystem::path& p : {exe.parent_path() / ASMC_MPI_MODULE,
                                         exe.parent_path().parent_path() / "lib" / "asmc" / ASMC_MPI_MODULE}) {
    module = ::dlopen(p.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (module) break;
    tried += (tried.empty() ? "" : "; ") + std::string(::dlerror());
  }
  if (!module) {
    if (speaks) std::cerr << "asmc: error: MPI launcher found, but its module does not load: " << tried << "\n";
    return 2;
  }
  const auto entry = reinterpret_cast<AsmcTransportEntry>(::dlsym(module, "asmc_mpi_transport"));
  g.mpi = entry ? entry() : nullptr;
  if (!g.mpi || g.mpi->abi != ASMC_TRANSPORT_ABI) {
    if (speaks) std::cerr << "asmc: error: " << ASMC_MPI_MODULE << " is of another asmc build; rebuild asmc\n";
    return 2;
  }
  char err[256] = "";
  if (g.mpi->init(&g.rank, &g.size, &g.local_size, err, sizeof err) != 0) {
    if (speaks) std::cerr << "asmc: error: MPI: " << err << "\n";
    return 2;
  }
  g.members_sent.assign(static_cast<std::size_t>(g.size), 0);
  g.holds_members.assign(static_cast<std::size_t>(g.size), false);
  g.rank_seconds.assign(static_cast<std::size_t>(g.size), 0.0);
  if (g.rank == 0 && g.size > 1) SetEnsembleRunner(&Distribute);
  return 0;
#endif
}

bool Active() { return g.mpi != nullptr && g.size > 1; }
bool UnderLauncher() { return g.launched; }
int Rank() { return g.rank; }
int Size() { return g.size; }

int DefaultThreads() { return std::max(1, HardwareThreads() / std::max(1, g.local_size)); }

int Serve() {
  std::vector<EnsembleMember> members;
  for (;;) {
    Backoff backoff;
    std::string request;
    int from = -1;
    for (;;) {
      request = Receive(0, kTagRequest, &from);
      if (!request.empty()) break;
      backoff.Pause();
    }
    if (request == "\x01") {
      std::cerr << "asmc: error: MPI rank " << g.rank << " lost rank 0\n";
      return kExitRankFailed;
    }
    wire::Reader rd(request);
    RequestHeader h;
    try {
      h = rd.Get<RequestHeader>();
    } catch (const std::exception&) {
      h.magic = 0;
    }
    if (h.magic != kRequestMagic) {
      std::cerr << "asmc: error: MPI rank " << g.rank << " got a message that is not an asmc request\n";
      return kExitRankFailed;
    }
    if (h.kind == kStop) break;
    std::string reply;
    if (h.kind == kEcho) {
      ReplyHeader out;
      wire::Writer w;
      w.Put(out);
      reply = w.Take();
      reply.resize(static_cast<std::size_t>(std::max<long>(h.echo_bytes, static_cast<long>(reply.size()))), '\0');
    } else {
      reply = Answer(h, rd, members);
    }
    const int handle = g.mpi->isend(reply.data(), static_cast<long>(reply.size()), 0, kTagReply);
    while (handle >= 0 && g.mpi->test_send(handle) == 0) backoff.Pause();
  }
  g.mpi->finalize();
  return 0;
}

int Finish(int status) {
  if (!g.mpi) return status;
  if (g.rank == 0 && g.size > 1) {
    SetSignalNote("");
    if (g.failed) {
      std::cerr.flush();
      g.mpi->abort(status);
      return status;
    }
    try {
      if (const char* stats = Env("ASMC_MPI_STATS")) WriteStats(stats);
      RequestHeader h;
      h.kind = kStop;
      wire::Writer w;
      w.Put(h);
      const std::string stop = w.Take();
      std::vector<std::pair<int, const std::string*>> sends;
      for (int r = 1; r < g.size; ++r) sends.emplace_back(r, &stop);
      SendAll(sends, kTagRequest, 30.0, "at the end of the job");
    } catch (const std::exception& e) {
      std::cerr << "asmc: error: " << e.what() << "\n";
      g.mpi->abort(kExitRankFailed);
      return kExitRankFailed;
    }
  }
  g.mpi->finalize();
  return status;
}

}  // namespace asmc::app::cluster
