// The MPI runtime of asmc (cluster/cluster.h): rank 0 deals each
// ensemble's members out to the ranks and puts their metrics back in
// order; every other rank evaluates its pieces.

#include "cluster/cluster.h"

#include <dlfcn.h>
#include <signal.h>
#include <sched.h>
#include <sysexits.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <memory>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "cluster/mpi_transport.h"
#include "core/batch_simulator.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/scenario.h"
#include "core/stop.h"
#include "core/wire.h"
#include "core/format.h"

namespace asmc::cluster {
namespace {

using Clock = std::chrono::steady_clock;

/// What a failed job leaves the user, as the command set it (SetRecovery).
std::string& RecoveryText() {
  static std::string text = "the job keeps nothing; run it again";
  return text;
}

/// The end of a rank-failure message: what survives and how to go on,
/// capitalised where it starts a sentence.
std::string Recovery(bool capital) {
  std::string text = RecoveryText();
  if (capital && !text.empty()) text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  return text;
}

constexpr int kTagRequest = 11;
constexpr int kTagReply = 12;
constexpr std::uint32_t kRequestMagic = 0x51434d41;  // "AMCQ"
constexpr std::uint32_t kReplyMagic = 0x52434d41;    // "AMCR"
enum Kind : std::uint32_t { kStop = 0, kEvaluate = 1, kEcho = 2 };
enum Status : std::uint32_t { kOk = 0, kBadInput = 1, kFailed = 2 };
/// How a piece names its members: indices into the ensemble the rank holds,
/// the same after a new ensemble, or the members themselves.
enum MemberMode : std::int32_t { kIndices = 0, kEnsembleThenIndices = 1, kPieceMembers = 2 };

struct RequestHeader {
  std::uint32_t magic = kRequestMagic;
  std::uint32_t kind = kEvaluate;
  std::uint64_t evaluation = 0;
  std::int32_t threads = 0;
  std::int32_t with_members = 0;  ///< a MemberMode: how the piece's members come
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
  Host host;
  int rank = 0, size = 1, local_size = 1;
  double fixed_timeout = 0.0;  ///< ASMC_RANK_TIMEOUT [s]; 0: 10 x rank 0's own time, at least 60 s
  bool failed = false;         ///< a rank failed: Finish aborts the job
  bool stopped = false;        ///< a stop request ended an evaluation
  std::uint64_t evaluation = 0;
  std::vector<std::uint64_t> members_sent;  ///< per rank: fingerprint of the members it holds
  std::vector<bool> holds_members;
  std::mutex mutex;
  // Statistics for ASMC_MPI_STATS.
  std::vector<double> request_bytes, reply_bytes;      ///< per message (one piece)
  std::vector<double> rank_bytes_out, rank_bytes_back;  ///< per rank and evaluation
  double reply_total = 0.0, members_answered = 0.0;     ///< over the job, from ranks other than 0
  double member_steps = 0.0, evaluation_seconds = 0.0;
  std::vector<double> rank_seconds;  ///< per rank: time on its pieces
  std::vector<double> rank_members;  ///< per rank: members it ran
  double own_seconds_per_step = 0.0;  ///< rank 0's slowest piece, per member-step: the base of the timeout
  /// Per rank, over the job so far: time and member-steps of its pieces,
  /// and their ratio (0: not timed yet). An average over the whole job, so
  /// that one noisy evaluation does not swing the split.
  std::vector<double> busy_seconds, busy_steps, seconds_per_step;
  long pieces = 0;  ///< pieces sent to ranks other than 0
  std::uint64_t last_ensemble = 0;  ///< fingerprint of the last evaluation's members
  long ensemble_bytes = 0;          ///< size of the last ensemble sent whole
};
State g;

/// The line the host's signal handler prints (cluster::Host::signal_note).
void SignalNote(const std::string& line) {
  if (g.host.signal_note) g.host.signal_note(line);
}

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

/// How rank 0 deals one evaluation's members: in pieces of the members
/// sorted longest run first, each handed to a rank as it frees up, so that
/// a slower core or node takes fewer members instead of holding the job
/// back. Once an evaluation has timed every rank (a tuning job's later
/// evaluations), each rank's first piece is three quarters of its share of
/// the steps in proportion to its speed, and only the rest is dealt as
/// ranks free up. Otherwise (a first evaluation, a validation) pieces start
/// at half of each rank's share and shrink as the work runs out: half of
/// the rest's share per rank (guided self-scheduling), never under one lane
/// group per thread. Rank 0 runs pieces of its own in a thread beside the
/// one that talks to MPI.
class Dealer {
 public:
  Dealer(const Scenario& scenario, const std::vector<EnsembleMember>& members, int threads, std::uint64_t evaluation,
         const RunContext& context)
      : scenario_(scenario), members_(members), threads_(threads), evaluation_(evaluation), context_(context.Here()) {
    const int n = static_cast<int>(members.size());
    auto steps_of = [&](const EnsembleMember& m) {
      const double ts = m.control_period > 0.0 ? m.control_period : scenario.simulation.control_period;
      return std::lround(scenario.simulation.duration / ts);
    };
    order_.resize(static_cast<std::size_t>(n));
    steps_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order_[static_cast<std::size_t>(i)] = i;
    for (int i = 0; i < n; ++i) {
      steps_[static_cast<std::size_t>(i)] = steps_of(members[static_cast<std::size_t>(i)]);
      left_steps_ += static_cast<double>(steps_[static_cast<std::size_t>(i)]);
    }
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
      return steps_[static_cast<std::size_t>(a)] > steps_[static_cast<std::size_t>(b)];
    });
    const int t = threads > 0 ? threads : DefaultThreads();
    const int per_rank = (n + g.size - 1) / std::max(1, g.size);
    min_piece_ = std::max(1, std::min(kBatchLanes * t, per_rank));
    // Each rank's speed, from the last evaluation that timed them all.
    double sum = 0.0;
    for (double sps : g.seconds_per_step) sum += sps > 0.0 ? 1.0 / sps : 0.0;
    const bool all_timed = std::all_of(g.seconds_per_step.begin(), g.seconds_per_step.end(),
                                       [](double sps) { return sps > 0.0; });
    first_share_.assign(static_cast<std::size_t>(g.size), 0.0);
    by_speed_ = all_timed && sum > 0.0;
    if (by_speed_)
      for (int r = 1; r < g.size; ++r)
        first_share_[static_cast<std::size_t>(r)] =
            left_steps_ / g.seconds_per_step[static_cast<std::size_t>(r)] / sum;
  }

  /// The next piece for `rank` (indices into the members), empty when none
  /// is left.
  std::vector<int> Take(int rank) {
    std::lock_guard<std::mutex> lock(take_mutex_);
    const int n = static_cast<int>(order_.size());
    if (next_ >= n || stop_taking_) return {};
    double& first = first_share_[static_cast<std::size_t>(rank)];
    const double target = rank == 0 && by_speed_ ? left_steps_ : first > 0.0 ? first : left_steps_ / (2.0 * g.size);
    first = 0.0;
    int p = 0;
    double acc = 0.0;
    while (next_ + p < n && (p < min_piece_ || acc < target))
      acc += static_cast<double>(steps_[static_cast<std::size_t>(order_[static_cast<std::size_t>(next_ + p)])]), ++p;
    // Whole lane groups, to the nearest; the last piece takes what is left.
    if (p > kBatchLanes) p = std::min(n - next_, std::max(min_piece_, (p + kBatchLanes / 2) / kBatchLanes * kBatchLanes));
    std::vector<int> piece(order_.begin() + next_, order_.begin() + next_ + p);
    next_ += p;
    left_steps_ -= Steps(piece);
    return piece;
  }
  void StopTaking() {
    std::lock_guard<std::mutex> lock(take_mutex_);
    stop_taking_ = true;
  }
  double Steps(const std::vector<int>& piece) const {
    double s = 0.0;
    for (int i : piece) s += static_cast<double>(steps_[static_cast<std::size_t>(i)]);
    return s;
  }

  std::vector<RunMetrics> Run(EnsemblePath* path);

 private:
  struct Outstanding {
    std::vector<int> piece;
    Clock::time_point sent;
    double steps = 0.0;
    std::unique_ptr<std::string> request;  ///< the message, until its send is done
    int handle = -1;                       ///< the send's handle
  };
  /// Waits for a send to be done (an answered piece's is) and frees it.
  static void Complete(Outstanding& o) {
    Backoff backoff;
    while (o.handle >= 0 && g.mpi->test_send(o.handle) == 0) backoff.Pause();
    o.handle = -1;
  }
  void Send(int rank, std::vector<int> piece);
  void Receive(int from, const std::string& reply);
  void Note();
  void RunOwn();
  /// A stop request: gives the evaluation up and throws Stopped.
  [[noreturn]] void Abandon();
  double Timeout(double steps) const;

  const Scenario& scenario_;
  const std::vector<EnsembleMember>& members_;
  const int threads_;
  const std::uint64_t evaluation_;
  const RunContext context_;  ///< the stop request rank 0 watches, evaluating here
  std::vector<int> order_;
  std::vector<long> steps_;
  int min_piece_ = 1;
  std::vector<double> first_share_;  ///< per rank: the steps of its first piece (0: guided)
  bool by_speed_ = false;            ///< every rank's speed is known: one piece each, in proportion
  double left_steps_ = 0.0;
  std::mutex take_mutex_;
  int next_ = 0;
  bool stop_taking_ = false;

  std::string scenario_bytes_, ensemble_bytes_;
  std::uint64_t ensemble_fp_ = 0;
  bool broadcast_ = false;  ///< the whole ensemble goes to each rank once; pieces name indices
  std::vector<std::deque<Outstanding>> outstanding_;  ///< per rank, in the order sent
  std::vector<double> bytes_out_, bytes_back_;  ///< per rank, this evaluation
  std::vector<double> busy_seconds_, busy_steps_;  ///< per rank, this evaluation: time and steps of its pieces

  std::vector<RunMetrics> results_;
  EnsemblePath path_;
  std::string bad_input_;
  std::exception_ptr own_error_;
  std::atomic<bool> own_done_{false};
  mutable std::mutex own_mutex_;  ///< guards results_, path_ and the timings against rank 0's own pieces
};

/// An ensemble evaluated again that is at most this big goes to each rank
/// whole, once, and the rank keeps it: a tuning job then sends its members
/// once, and each evaluation a few hundred bytes per piece. Else each piece
/// carries its own members.
constexpr std::size_t kBroadcastBytes = std::size_t{4} << 20;

double Dealer::Timeout(double steps) const {
  if (g.fixed_timeout > 0.0) return g.fixed_timeout;
  // Ten times what rank 0 would take for the piece, at least a minute; none
  // while rank 0 has not yet timed a piece and is still at work.
  double per_step = 0.0;
  {
    std::lock_guard<std::mutex> lock(own_mutex_);
    per_step = g.own_seconds_per_step;
  }
  if (per_step > 0.0) return std::max(60.0, 10.0 * steps * per_step);
  return own_done_.load() ? 60.0 : std::numeric_limits<double>::infinity();
}

void Dealer::Send(int rank, std::vector<int> piece) {
  const auto r = static_cast<std::size_t>(rank);
  RequestHeader h;
  h.evaluation = evaluation_;
  h.threads = threads_;
  wire::Writer body;
  if (broadcast_) {
    h.with_members = kIndices;
    if (!g.holds_members[r] || g.members_sent[r] != ensemble_fp_) {
      h.with_members = kEnsembleThenIndices;
      g.members_sent[r] = ensemble_fp_;
      g.holds_members[r] = true;
    }
    body.Put(static_cast<std::uint64_t>(piece.size()));
    for (int i : piece) body.Put(static_cast<std::uint32_t>(i));
  } else {
    h.with_members = kPieceMembers;
    g.holds_members[r] = false;
    body.Put(static_cast<std::uint64_t>(piece.size()));
    for (int i : piece) wire::Put(body, members_[static_cast<std::size_t>(i)]);
  }
  wire::Writer w;
  w.Put(h);
  std::string req = w.Take() + scenario_bytes_;
  if (h.with_members == kEnsembleThenIndices) req += ensemble_bytes_;
  req += body.bytes();
  bytes_out_[r] += static_cast<double>(req.size());
  g.request_bytes.push_back(static_cast<double>(req.size()));
  Outstanding o;
  o.steps = Steps(piece);
  o.piece = std::move(piece);
  o.request = std::make_unique<std::string>(std::move(req));  // stays put while MPI sends it
  o.handle = g.mpi->isend(o.request->data(), static_cast<long>(o.request->size()), rank, kTagRequest);
  if (o.handle < 0) {
    g.failed = true;
    throw RankFailure("MPI: could not send evaluation " + std::to_string(evaluation_) + " to rank " +
                      std::to_string(rank));
  }
  ++g.pieces;
  o.sent = Clock::now();
  outstanding_[r].push_back(std::move(o));
}

/// How long a stopped rank 0 waits for the other ranks' answers.
constexpr double kStopAnswerSeconds = 0.25;

/// Whether this process is being stopped too: a launcher ending the job
/// signals every rank at once, so a rank's failure may come just before
/// this process's own SIGTERM. Waits up to 0.1 s for it.
bool StopComing(const RunContext& context) {
  for (int k = 0; k < 20 && !context.StopRequested(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return context.StopRequested();
}

void Dealer::Note() {
  std::vector<int> pending;
  for (int r = 1; r < g.size; ++r)
    if (!outstanding_[static_cast<std::size_t>(r)].empty()) pending.push_back(r);
  SignalNote("during evaluation " + std::to_string(evaluation_) + " (" + std::to_string(members_.size()) +
                " members on " + std::to_string(g.size) + " MPI ranks), which " +
                (pending.size() == 1 ? "rank " : "ranks ") + (pending.empty() ? "0" : RankList(pending)) +
                " had not answered yet" +
                "; a rank the launcher reports dead ended the job. " + Recovery(true));
}

void Dealer::Receive(int from, const std::string& reply) {
  const auto r = static_cast<std::size_t>(from);
  const std::string doing = "in evaluation " + std::to_string(evaluation_);
  try {
    if (from <= 0 || from >= g.size || outstanding_[r].empty())
      throw std::runtime_error("an answer it was not asked for");
    wire::Reader rd(reply);
    const auto h = rd.Get<ReplyHeader>();
    if (h.magic != kReplyMagic || h.evaluation != evaluation_)
      throw std::runtime_error("an answer to evaluation " + std::to_string(h.evaluation));
    Outstanding o = std::move(outstanding_[r].front());
    outstanding_[r].pop_front();
    Complete(o);
    g.reply_bytes.push_back(static_cast<double>(reply.size()));
    g.reply_total += static_cast<double>(reply.size()), g.members_answered += static_cast<double>(o.piece.size());
    if (h.status == kBadInput) {
      if (bad_input_.empty()) bad_input_ = rd.GetString();
      StopTaking();
    } else if (h.status != kOk) {
      if (StopComing(context_)) Abandon();  // the rank was stopped with this one
      g.failed = true;
      throw RankFailure("MPI rank " + std::to_string(from) + " failed " + doing + ": " + rd.GetString());
    } else {
      if (h.count != static_cast<std::int32_t>(o.piece.size()))
        throw std::runtime_error(std::to_string(h.count) + " results for " + std::to_string(o.piece.size()) +
                                 " members");
      std::lock_guard<std::mutex> lock(own_mutex_);
      for (int i : o.piece) results_[static_cast<std::size_t>(i)] = wire::GetMetrics(rd);
      rd.ExpectEnd();
      g.rank_seconds[r] += h.seconds;
      busy_seconds_[r] += h.seconds, busy_steps_[r] += o.steps;
      g.rank_members[r] += static_cast<double>(o.piece.size());
      path_.lane_members += h.lane_members, path_.scalar_members += h.scalar_members;
      path_.groups = std::max(path_.groups, h.groups);
    }
    bytes_back_[r] += static_cast<double>(reply.size());
  } catch (const RankFailure&) {
    throw;
  } catch (const Stopped&) {
    throw;
  } catch (const std::exception& e) {
    g.failed = true;
    throw InternalError("MPI: rank " + std::to_string(from) + " answered " + doing + " with " + e.what());
  }
}

void Dealer::Abandon() {
  g.stopped = true;
  StopTaking();
  // A launcher that ends the job signals every rank at once, and a rank so
  // stopped answers its pieces at once ("stopped"). One that stays silent
  // died or hangs: its death is why the launcher ends the job.
  const auto start = Clock::now();
  Backoff backoff;
  while (Seconds(start) < kStopAnswerSeconds) {
    bool waiting = false;
    for (const auto& q : outstanding_) waiting = waiting || !q.empty();
    if (!waiting) break;
    int from = -1;
    const std::string reply = cluster::Receive(-1, kTagReply, &from);
    if (reply == "\x01") break;
    if (reply.empty()) {
      backoff.Pause();
      continue;
    }
    if (from > 0 && from < g.size && !outstanding_[static_cast<std::size_t>(from)].empty()) {
      Complete(outstanding_[static_cast<std::size_t>(from)].front());
      outstanding_[static_cast<std::size_t>(from)].pop_front();
    }
  }
  std::vector<int> silent;
  int held = 0;
  for (int r = 1; r < g.size; ++r) {
    auto& q = outstanding_[static_cast<std::size_t>(r)];
    if (!q.empty()) silent.push_back(r);
    // A send still in flight keeps its buffer, which MPI may still read,
    // until the process exits (rank 0 leaves without MPI_Finalize).
    for (Outstanding& o : q) held += static_cast<int>(o.piece.size()), static_cast<void>(o.request.release());
  }
  if (!silent.empty()) {
    g.failed = true;
    throw RankFailure(std::string("MPI ") + (silent.size() == 1 ? "rank " : "ranks ") + RankList(silent) + " of " +
                      std::to_string(g.size) + " died or hang" + (silent.size() == 1 ? "s" : "") +
                      ": no answer to evaluation " + std::to_string(evaluation_) + " (" + std::to_string(held) +
                      " of its " + std::to_string(members_.size()) +
                      " members) when the launcher ended the job; " + Recovery(false));
  }
  throw Stopped();
}

void Dealer::RunOwn() {
  try {
    for (std::vector<int> piece = Take(0); !piece.empty(); piece = Take(0)) {
      std::vector<EnsembleMember> mine;
      mine.reserve(piece.size());
      for (int i : piece) mine.push_back(members_[static_cast<std::size_t>(i)]);
      EnsemblePath own;
      const auto start = Clock::now();
      std::vector<RunMetrics> part =
          EvaluateEnsembleHere(scenario_, mine, threads_ > 0 ? threads_ : DefaultThreads(), &own, context_);
      const double seconds = Seconds(start);
      std::lock_guard<std::mutex> lock(own_mutex_);
      for (std::size_t k = 0; k < piece.size(); ++k) results_[static_cast<std::size_t>(piece[k])] = std::move(part[k]);
      g.rank_seconds[0] += seconds;
      const double steps = Steps(piece);
      busy_seconds_[0] += seconds, busy_steps_[0] += steps;
      g.rank_members[0] += static_cast<double>(piece.size());
      if (steps > 0.0) g.own_seconds_per_step = std::max(g.own_seconds_per_step, seconds / steps);
      path_.lane_members += own.lane_members, path_.scalar_members += own.scalar_members;
      path_.groups = std::max(path_.groups, own.groups);
    }
  } catch (...) {
    own_error_ = std::current_exception();
    StopTaking();
  }
  own_done_ = true;
}

std::vector<RunMetrics> Dealer::Run(EnsemblePath* path) {
  const auto start = Clock::now();
  results_.assign(members_.size(), RunMetrics{});
  outstanding_.clear();
  outstanding_.resize(static_cast<std::size_t>(g.size));
  bytes_out_.assign(static_cast<std::size_t>(g.size), 0.0);
  bytes_back_.assign(static_cast<std::size_t>(g.size), 0.0);
  busy_seconds_.assign(static_cast<std::size_t>(g.size), 0.0);
  busy_steps_.assign(static_cast<std::size_t>(g.size), 0.0);
  wire::Writer sw;
  wire::PutEvaluationScenario(sw, scenario_);
  scenario_bytes_ = sw.Take();
  wire::Writer mw;
  mw.Put(static_cast<std::uint64_t>(members_.size()));
  for (const EnsembleMember& m : members_) wire::Put(mw, m);
  // An ensemble met again (a tuning job's) goes to each rank whole, once;
  // pieces then name indices. The first time, each piece carries its own.
  ensemble_fp_ = wire::Fingerprint(mw.bytes());
  broadcast_ = mw.bytes().size() <= kBroadcastBytes && ensemble_fp_ == g.last_ensemble;
  g.last_ensemble = ensemble_fp_;
  if (broadcast_) {
    g.ensemble_bytes = static_cast<long>(mw.bytes().size());
    ensemble_bytes_ = mw.Take();
  }

  // A first piece to every other rank, then rank 0's own thread starts,
  // then a second piece to each (so no rank waits on a round trip) while
  // there is enough left for every rank to have one more.
  for (int r = 1; r < g.size; ++r) {
    std::vector<int> piece = Take(r);
    if (piece.empty()) break;
    Send(r, std::move(piece));
  }
  Note();
  // Dealt by speed, every rank has its piece and rank 0 takes the rest in
  // this thread; else rank 0 computes beside this thread, which deals.
  std::thread own;
  if (by_speed_)
    RunOwn();
  else
    own = std::thread([this] { RunOwn(); });
  struct Joiner {
    std::thread& t;
    Dealer& d;
    ~Joiner() {
      d.StopTaking();
      if (t.joinable()) t.join();
    }
  } joiner{own, *this};

  Backoff backoff;
  for (;;) {
    if (context_.StopRequested()) Abandon();
    bool waiting = false;
    for (const auto& q : outstanding_) waiting = waiting || !q.empty();
    if (!waiting && own_done_.load()) break;
    int from = -1;
    const std::string reply = cluster::Receive(-1, kTagReply, &from);
    if (reply == "\x01") {
      if (StopComing(context_)) Abandon();
      g.failed = true;
      throw RankFailure("MPI: receiving evaluation " + std::to_string(evaluation_) + " failed");
    }
    if (!reply.empty()) {
      Receive(from, reply);
      if (std::vector<int> piece = Take(from); !piece.empty()) Send(from, std::move(piece));
      Note();
      backoff = Backoff();
      continue;
    }
    for (int r = 1; r < g.size; ++r) {
      const auto& q = outstanding_[static_cast<std::size_t>(r)];
      if (q.empty()) continue;
      const double timeout = Timeout(q.front().steps);
      if (Seconds(q.front().sent) <= timeout) continue;
      if (context_.StopRequested()) Abandon();
      g.failed = true;
      int held = 0;
      for (const Outstanding& o : q) held += static_cast<int>(o.piece.size());
      throw RankFailure("MPI rank " + std::to_string(r) + " of " + std::to_string(g.size) +
                        " gave no answer within " + Text(timeout) + " s to evaluation " +
                        std::to_string(evaluation_) + " (it holds " + std::to_string(held) + " of its " +
                        std::to_string(members_.size()) + " members): it hangs or died; the job ends; " +
                        Recovery(false));
    }
    // While rank 0's own thread computes, nap (its cores are busy): until
    // about halfway to the first answer due, as the ranks' speeds so far
    // tell, between 100 us and 5 ms; 500 us while no rank is timed.
    if (own_done_.load()) {
      backoff.Pause();
    } else {
      double due = std::numeric_limits<double>::infinity();
      for (int r = 1; r < g.size; ++r) {
        const auto& q = outstanding_[static_cast<std::size_t>(r)];
        const double sps = g.seconds_per_step[static_cast<std::size_t>(r)];
        if (!q.empty() && sps > 0.0) due = std::min(due, q.front().steps * sps - Seconds(q.front().sent));
      }
      const double nap = std::isfinite(due) ? std::clamp(due / 2.0, 100e-6, 5e-3) : 500e-6;
      std::this_thread::sleep_for(std::chrono::duration<double>(nap));
    }
  }
  if (own.joinable()) own.join();
  SignalNote("after evaluation " + std::to_string(evaluation_) + " (on " + std::to_string(g.size) +
                " MPI ranks); " + Recovery(false));
  if (own_error_) std::rethrow_exception(own_error_);
  if (!bad_input_.empty()) throw std::invalid_argument(bad_input_);
  for (int r = 1; r < g.size; ++r) {
    g.rank_bytes_out.push_back(bytes_out_[static_cast<std::size_t>(r)]);
    g.rank_bytes_back.push_back(bytes_back_[static_cast<std::size_t>(r)]);
  }
  g.evaluation_seconds += Seconds(start);
  for (const RunMetrics& m : results_) g.member_steps += static_cast<double>(m.steps);
  for (std::size_t r = 0; r < busy_steps_.size(); ++r) {
    g.busy_seconds[r] += busy_seconds_[r], g.busy_steps[r] += busy_steps_[r];
    if (g.busy_steps[r] > 0.0 && g.busy_seconds[r] > 0.0) g.seconds_per_step[r] = g.busy_seconds[r] / g.busy_steps[r];
  }
  if (path) *path = path_;
  return std::move(results_);
}

std::vector<RunMetrics> Distribute(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                   int threads, EnsemblePath* path, const RunContext& context) {
  std::lock_guard<std::mutex> lock(g.mutex);
  if (path) *path = EnsemblePath{};
  Dealer dealer(scenario, members, threads, ++g.evaluation, context);
  return dealer.Run(path);
}

/// Set on a rank other than 0 by SIGINT or SIGTERM (Serve).
std::atomic<bool> g_serve_stop{false};
std::atomic<int> g_serve_signal{0};
extern "C" void OnServeSignal(int sig) {
  g_serve_signal.store(sig);
  g_serve_stop.store(true);
}

std::string StoppedBy() {
  return std::string("it was stopped by ") + (g_serve_signal.load() == SIGINT ? "SIGINT" : "SIGTERM");
}

std::string Answer(const RequestHeader& h, wire::Reader& rd, std::vector<EnsembleMember>& ensemble) {
  ReplyHeader out;
  out.evaluation = h.evaluation;
  wire::Writer body;
  const auto start = Clock::now();
  try {
    RunContext here;
    here.stop = &g_serve_stop;
    here.ThrowIfStopped();  // a stopped rank answers every later piece "stopped"
    const Scenario scenario = wire::GetEvaluationScenario(rd);
    auto read_members = [&rd] {
      std::vector<EnsembleMember> v(static_cast<std::size_t>(rd.Get<std::uint64_t>()));
      for (EnsembleMember& m : v) m = wire::GetMember(rd);
      return v;
    };
    if (h.with_members == kEnsembleThenIndices) ensemble = read_members();
    std::vector<EnsembleMember> piece;
    if (h.with_members == kPieceMembers) {
      piece = read_members();
    } else {
      const auto count = rd.Get<std::uint64_t>();
      for (std::uint64_t k = 0; k < count; ++k) {
        const auto i = rd.Get<std::uint32_t>();
        if (i >= ensemble.size()) throw std::runtime_error("a member index past the ensemble it holds");
        piece.push_back(ensemble[i]);
      }
    }
    rd.ExpectEnd();
    EnsemblePath path;
    const std::vector<RunMetrics> runs =
        EvaluateEnsembleHere(scenario, piece, h.threads > 0 ? h.threads : DefaultThreads(), &path, here);
    out.lane_members = path.lane_members, out.scalar_members = path.scalar_members, out.groups = path.groups;
    out.count = static_cast<std::int32_t>(runs.size());
    for (const RunMetrics& m : runs) wire::Put(body, m);
  } catch (const Stopped&) {
    out.status = kFailed;
    body = wire::Writer{};
    body.PutString(StoppedBy());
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
      << ",\n  \"request_bytes_per_piece\": " << req << ",\n  \"reply_bytes_per_piece\": " << rep
      << ",\n  \"reply_bytes_per_member\": " << (g.members_answered > 0 ? g.reply_total / g.members_answered : 0.0)
      << ",\n  \"request_bytes_per_rank\": " << static_cast<long>(Median(g.rank_bytes_out))
      << ",\n  \"reply_bytes_per_rank\": " << static_cast<long>(Median(g.rank_bytes_back))
      << ",\n  \"exchange_seconds_median\": " << Median(times)
      << ",\n  \"exchange_seconds_p90\": " << times[times.size() * 9 / 10]
      << ",\n  \"ensemble_bytes\": " << g.ensemble_bytes << ",\n  \"pieces_sent\": " << g.pieces << ",\n  \"member_steps\": " << g.member_steps << ",\n  \"evaluation_seconds\": " << g.evaluation_seconds
      << ",\n  \"rank_seconds\": [";
  for (std::size_t r = 0; r < g.rank_seconds.size(); ++r) out << (r ? ", " : "") << g.rank_seconds[r];
  out << "],\n  \"rank_members\": [";
  for (std::size_t r = 0; r < g.rank_members.size(); ++r) out << (r ? ", " : "") << g.rank_members[r];
  out << "],\n  \"member_steps_per_second\": "
      << (g.evaluation_seconds > 0 ? g.member_steps / g.evaluation_seconds : 0.0) << ",\n  \"mpi\": \""
      << g.mpi->library_version() << "\"\n}\n";
}

}  // namespace

void SetRecovery(const std::string& what_survives) { RecoveryText() = what_survives; }

int Start(const Host& host) {
  g.host = host;
  bool launched = false;
  int env_rank = -1, env_size = -1;
  LaunchedAs(&launched, &env_rank, &env_size);
  if (!launched || env_size == 1) return 0;
  const bool speaks = env_rank <= 0;  // only rank 0 prints why the job cannot start
  if (const char* t = Env("ASMC_RANK_TIMEOUT")) {
    double v = 0.0;
    if (!ParseFiniteNumber(t, &v) || !(v > 0.0)) {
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
  std::string tried;
  void* module = host.load_module ? host.load_module(ASMC_MPI_MODULE, true, &tried) : nullptr;
  if (!module) {
    if (speaks) std::cerr << "asmc: error: MPI launcher found, but its module does not load: " << tried << "\n";
    return EX_UNAVAILABLE;
  }
  const auto entry = reinterpret_cast<AsmcTransportEntry>(::dlsym(module, "asmc_mpi_transport"));
  g.mpi = entry ? entry() : nullptr;
  if (!g.mpi || g.mpi->abi != ASMC_TRANSPORT_ABI) {
    if (speaks) std::cerr << "asmc: error: " << ASMC_MPI_MODULE << " is of another asmc build; rebuild asmc\n";
    return EX_UNAVAILABLE;
  }
  char err[256] = "";
  if (g.mpi->init(&g.rank, &g.size, &g.local_size, err, sizeof err) != 0) {
    if (speaks) std::cerr << "asmc: error: MPI: " << err << "\n";
    return 2;
  }
  g.members_sent.assign(static_cast<std::size_t>(g.size), 0);
  g.holds_members.assign(static_cast<std::size_t>(g.size), false);
  g.rank_seconds.assign(static_cast<std::size_t>(g.size), 0.0);
  g.rank_members.assign(static_cast<std::size_t>(g.size), 0.0);
  g.seconds_per_step.assign(static_cast<std::size_t>(g.size), 0.0);
  g.busy_seconds.assign(static_cast<std::size_t>(g.size), 0.0);
  g.busy_steps.assign(static_cast<std::size_t>(g.size), 0.0);
  return 0;
#endif
}

bool Active() { return g.mpi != nullptr && g.size > 1; }
EnsembleRunner Runner() { return Active() && g.rank == 0 ? &Distribute : nullptr; }
int Rank() { return g.rank; }
int Size() { return g.size; }

int DefaultThreads() { return std::max(1, HardwareThreads() / std::max(1, g.local_size)); }

int Serve() {
  // SIGINT or SIGTERM (from the launcher, which ends rank 0 with it) stops
  // the piece in flight and every later one, each answered as failed.
  // The rank does not exit by itself: a rank that ends makes the launcher
  // kill the others at once, rank 0 among them while it writes.
  struct sigaction sa {};
  sa.sa_handler = OnServeSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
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
    SignalNote("");
    // A job stopped by a signal from the launcher: the other ranks are
    // being ended with it, and cannot take part in MPI_Finalize.
    const bool signalled = g.stopped || (g.host.stop_signal && g.host.stop_signal() != 0);
    if (signalled) return status;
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

}  // namespace asmc::cluster
