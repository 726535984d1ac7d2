#include "app/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "app/cleanup.h"
#include "app/errors.h"
#include "core/format.h"

namespace asmc::app {

namespace fs = std::filesystem;

namespace {

/// The characters a temporary adds to an output's name.
constexpr std::size_t kTemporarySuffix = 24;

/// Where a path leads: its absolute form with symbolic links and ".."
/// resolved as far as the path exists, and its device and inode if it
/// exists.
struct FileIdentity {
  fs::path resolved;
  bool exists = false;
  dev_t device = 0;
  ino_t inode = 0;
};

FileIdentity Identify(const std::string& path) {
  FileIdentity id;
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec);
  if (ec) abs = fs::path(path);
  id.resolved = fs::weakly_canonical(abs, ec);
  if (ec) id.resolved = abs.lexically_normal();
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.device = st.st_dev;
    id.inode = st.st_ino;
  }
  return id;
}

bool SameFile(const FileIdentity& a, const FileIdentity& b) {
  if (a.exists && b.exists) return a.device == b.device && a.inode == b.inode;
  return a.resolved == b.resolved;
}

/// Where an output lands. A symbolic link is followed to its final target,
/// which is replaced (the link stays a link); a device, FIFO or socket is
/// written through, not replaced; a regular file's mode and owner pass to
/// its replacement.
struct OutputTarget {
  std::string path;      ///< the file written: the link's target where `given` is a link
  bool through = false;  ///< a device, FIFO or socket: its bytes are written into it
  int fd = -1;           ///< /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: this process's descriptor
  bool exists = false;   ///< a regular file stands there
  mode_t mode = 0;
  uid_t uid = 0;
  gid_t gid = 0;
};

/// The descriptor a path names, -1 when it names none.
int DescriptorOf(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::size_t n = std::strlen(prefix);
    if (path.size() <= n || path.compare(0, n, prefix) != 0) continue;
    int fd = 0;
    const auto [end, error] = std::from_chars(path.data() + n, path.data() + path.size(), fd);
    if (error == std::errc() && end == path.data() + path.size()) return fd;
  }
  return -1;
}

OutputTarget ResolveOutput(const std::string& given) {
  OutputTarget t;
  // The process's own stream: written into it, where it leads (a file the
  // shell opened keeps its place; a rename would leave the shell's file behind).
  if ((t.fd = DescriptorOf(given)) >= 0) {
    t.path = given;
    t.through = true;
    return t;
  }
  std::error_code ec;
  fs::path p(given);
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  t.path = p.lexically_normal().string();
  struct stat st {};
  if (::stat(t.path.c_str(), &st) == 0) {
    t.through = !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
    t.exists = S_ISREG(st.st_mode);
    t.mode = st.st_mode & 07777;
    t.uid = st.st_uid;
    t.gid = st.st_gid;
  }
  return t;
}

/// `file` lies inside the folder `dir` (at any depth).
bool Inside(const FileIdentity& file, const FileIdentity& dir) {
  const auto [d, f] = std::mismatch(dir.resolved.begin(), dir.resolved.end(), file.resolved.begin(),
                                    file.resolved.end());
  return d == dir.resolved.end() && f != file.resolved.end();
}

struct KnownInput {
  std::string label;  ///< the flag, or what the file is
  std::string path;   ///< as given
  FileIdentity id;
  InputUse use = InputUse::kInput;
};

struct KnownOutput {
  OutputPath output;
  FileIdentity id;
};

/// The process's inputs (every file read, and those a command named) and
/// the outputs its command declared.
std::vector<KnownInput>& Inputs() {
  static std::vector<KnownInput> inputs;
  return inputs;
}
std::vector<KnownOutput>& Outputs() {
  static std::vector<KnownOutput> outputs;
  return outputs;
}

/// What the input is, for a message: "the input of --scenario ('a.yaml')".
std::string Describe(const KnownInput& in) {
  const bool flag = in.label.rfind("--", 0) == 0;
  return (flag ? "the input of " : "the ") + in.label + " ('" + in.path + "')";
}

/// Throws when the output would write over the input.
void RefuseOverlap(const KnownOutput& out, const KnownInput& in) {
  if (in.use == InputUse::kRewritten) return;
  const OutputPath& o = out.output;
  bool hit = SameFile(out.id, in.id);
  if (!hit && o.folder) {
    const std::string ext = in.id.resolved.extension().string();
    hit = Inside(in.id, out.id) &&
          std::find(o.extensions.begin(), o.extensions.end(), ext) != o.extensions.end();
  }
  if (!hit) return;
  const std::string what = o.implied_by.empty() ? "'" + o.path + "' "
                                                : "'" + o.implied_by + "' means writing '" + o.path + "', which ";
  throw InputError(o.flag + ": " + what + (o.folder && !SameFile(out.id, in.id) ? "holds " : "is ") +
                   Describe(in) + "; an output never replaces an input, give " + o.flag + " another path");
}

/// Registers an input (once per file) and checks it against the declared
/// outputs.
void RememberInput(const std::string& label, const std::string& path, InputUse use) {
  KnownInput in{label, path, Identify(path), use};
  for (const KnownOutput& o : Outputs()) RefuseOverlap(o, in);
  for (KnownInput& k : Inputs())
    if (SameFile(k.id, in.id)) {
      // A file read again keeps the flag that named it.
      if (k.label.rfind("--", 0) != 0 && label.rfind("--", 0) == 0) k.label = label;
      k.id = in.id;
      if (use == InputUse::kInput) k.use = use;
      return;
    }
  Inputs().push_back(std::move(in));
}

/// Folders EnsureDirectory made while a transaction is open (defined below).
void RecordCreatedFolders(const std::vector<fs::path>& folders);

/// Throws when writing `target` would replace an input.
void RefuseInputTarget(const std::string& target) {
  KnownOutput out{OutputPath("output", target), Identify(target)};
  for (const KnownOutput& o : Outputs())
    if (SameFile(o.id, out.id)) out.output.flag = o.output.flag;
  for (const KnownInput& in : Inputs()) RefuseOverlap(out, in);
}

}  // namespace

namespace {
thread_local const InlineDocuments* t_documents = nullptr;
}  // namespace

InlineDocuments::InlineDocuments(std::map<std::string, std::string> documents)
    : documents_(std::move(documents)), outer_(t_documents) {
  t_documents = this;
}

InlineDocuments::~InlineDocuments() { t_documents = outer_; }

const std::string* InlineDocuments::Find(const std::string& name) {
  for (const InlineDocuments* d = t_documents; d != nullptr; d = d->outer_) {
    const auto it = d->documents_.find(name);
    if (it != d->documents_.end()) return &it->second;
  }
  return nullptr;
}

std::string ReadTextFile(const std::string& path, const std::string& what, InputUse use) {
  if (const std::string* text = InlineDocuments::Find(path)) return *text;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw MakeInputError(path, "cannot read " + what + ": it is a folder");
  const fs::file_status st = fs::status(path, ec);
  if (!ec && fs::exists(st) && !fs::is_regular_file(st))
    throw MakeInputError(path, "cannot read " + what + ": not a regular file (a device, pipe or socket)");
  if (!ec && fs::exists(st)) {
    const auto size = fs::file_size(path, ec);
    if (!ec && size > kMaxInputBytes)
      throw MakeInputError(path, "cannot read " + what + ": " + std::to_string(size) + " bytes, above the limit of " +
                                     std::to_string(kMaxInputBytes >> 20) + " MiB for an input file");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw MakeInputError(path, "cannot read " + what + " (" + std::strerror(errno) + ")");
  RememberInput(what, path, use);
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int error = errno;
      ::close(fd);
      throw MakeInputError(path, "cannot read " + what + ": read error (" + std::strerror(error) + ")");
    }
    if (got == 0) break;
    text.append(buf, static_cast<std::size_t>(got));
    if (text.size() > kMaxInputBytes) {
      ::close(fd);
      throw MakeInputError(path, "cannot read " + what + ": more than the limit of " +
                                     std::to_string(kMaxInputBytes >> 20) + " MiB for an input file");
    }
  }
  ::close(fd);
  return text;
}

void EnsureDirectory(const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  // The folders about to be made, outermost first, for the open transaction.
  std::vector<fs::path> missing;
  for (fs::path p = fs::absolute(path, ec).lexically_normal(); !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    missing.insert(missing.begin(), p);
    if (p == p.parent_path()) break;
  }
  // Registered before they exist: a signal that comes as they are made
  // removes them too (removing one not made yet does nothing).
  RecordCreatedFolders(missing);
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    throw MakeInputError(path, "cannot create folder (" + ec.message() + ")");
}

bool IsSameFile(const std::string& a, const std::string& b) { return SameFile(Identify(a), Identify(b)); }

void CheckOutputs(const std::vector<OutputPath>& outputs, const std::vector<InputPath>& inputs) {
  for (const InputPath& i : inputs)
    if (!i.path.empty()) RememberInput(i.flag, i.path, InputUse::kInput);
  std::vector<std::pair<fs::path, std::string>> seen;
  for (const OutputPath& o : outputs) {
    if (o.path.empty()) continue;
    std::error_code ec;
    const fs::path target = fs::absolute(o.path, ec).lexically_normal();
    const KnownOutput known{o, Identify(o.path)};
    for (const auto& [other, flag] : seen)
      if (other == target || other == known.id.resolved)
        throw InputError(o.flag + ": '" + o.path + "' is also the path of " + flag + "; give each output its own");
    seen.emplace_back(target, o.flag);
    seen.emplace_back(known.id.resolved, o.flag);
    for (const KnownInput& in : Inputs()) RefuseOverlap(known, in);
    // The temporary beside it ("." NAME ".tmp" PID "_" N) must fit the
    // system's limit on a name too.
    const std::size_t name = target.filename().string().size();
    if (!o.folder && name + kTemporarySuffix > NAME_MAX)
      throw InputError(o.flag + ": '" + o.path + "': a file name of " + std::to_string(name) +
                       " characters is too long (at most " + std::to_string(NAME_MAX - kTemporarySuffix) + ")");
    const fs::file_status st = fs::status(target, ec);
    const OutputTarget lands = ResolveOutput(o.path);
    if (!o.folder && lands.through) {  // a device, FIFO or socket: written through, if we may
      if (lands.fd < 0 && ::access(lands.path.c_str(), W_OK) != 0)
        throw InputError(o.flag + ": '" + o.path + "': cannot write into it (" + std::strerror(errno) + ")");
      Outputs().push_back(known);
      continue;
    }
    if (o.folder && fs::exists(st) && !fs::is_directory(st))
      throw InputError(o.flag + ": '" + o.path + "' is a file; a folder of figures is written here");
    if (!o.folder && fs::is_directory(st))
      throw InputError(o.flag + ": '" + o.path + "' is a folder; give a file name");
    // The nearest existing folder must be one we may write into.
    fs::path dir = o.folder ? target : fs::absolute(lands.path, ec).parent_path();
    fs::path first_missing;
    while (!dir.empty() && !fs::exists(dir, ec)) {
      first_missing = dir;
      dir = dir.parent_path();
    }
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec))
      throw InputError(o.flag + ": '" + o.path + "': '" + dir.string() + "' is a file, not a folder");
    if (::access(dir.c_str(), W_OK) != 0)
      throw InputError(o.flag + ": '" + o.path + "': cannot write into '" + dir.string() + "' (" +
                       std::strerror(errno) + ")");
    // A folder still to be made: made and removed now, so that a folder
    // that cannot be made (a read-only or virtual file system, a name too
    // long) is refused before the work, not after it.
    if (!first_missing.empty()) {
      // Registered first: a signal between the two calls removes it too.
      const TemporaryFolder probe(first_missing.string());
      if (::mkdir(first_missing.c_str(), 0777) != 0)
        throw InputError(o.flag + ": '" + o.path + "': cannot create the folder '" + first_missing.string() + "' (" +
                         std::strerror(errno) + ")");
      ::rmdir(first_missing.c_str());
    }
    Outputs().push_back(known);
  }
}

namespace {

struct Pending {
  std::string tmp, target;
  std::unique_ptr<TemporaryPath> registered;
};

/// The open transaction: its finished outputs, and the folders it created
/// (removed again, when empty, if it ends without Commit).
struct Transaction {
  std::vector<Pending> pending;
  std::vector<fs::path> created;
  std::vector<std::unique_ptr<TemporaryFolder>> created_registered;  ///< removed on a signal, where empty
};
Transaction* g_open = nullptr;
bool g_write_now = false;

std::string SystemReason(int error, const std::string& fallback) {
  return error ? std::strerror(error) : fallback;
}


[[noreturn]] void WriteFailed(const std::string& target, int error, const std::string& what = "cannot write output") {
  throw MakeInputError(target, what + " (" + SystemReason(error, "write failed") + ")");
}

/// Copies a finished temporary into a device, FIFO or socket, then removes
/// the temporary.
void WriteThrough(const std::string& tmp, const std::string& target) {
  std::error_code ec;
  const int in = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) WriteFailed(target, errno);
  const int own = DescriptorOf(target);
  if (own >= 0) {
    std::cout.flush();
    std::fflush(nullptr);
  }
  // A FIFO nobody reads would block for ever: refuse it instead.
  const int out = own >= 0 ? ::dup(own) : ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (out < 0) {
    const int error = errno;
    ::close(in);
    fs::remove(tmp, ec);
    if (error == ENXIO) WriteFailed(target, error, "cannot write output: nothing reads this FIFO or socket");
    WriteFailed(target, error);
  }
  const int flags = own >= 0 ? -1 : ::fcntl(out, F_GETFL);
  if (flags >= 0) ::fcntl(out, F_SETFL, flags & ~O_NONBLOCK);
  char buf[1 << 16];
  int error = 0;
  for (;;) {
    const ssize_t got = ::read(in, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) error = errno;
    if (got <= 0) break;
    if (!WriteAll(out, buf, static_cast<std::size_t>(got))) {
      error = errno;
      break;
    }
  }
  ::close(in);
  if (::close(out) != 0 && error == 0 && errno != EINTR) error = errno;
  fs::remove(tmp, ec);
  if (error != 0) WriteFailed(target, error);
}

void RenameNow(const std::string& tmp, const std::string& target) {
  RefuseInputTarget(target);
  const OutputTarget t = ResolveOutput(target);
  if (t.through) {
    WriteThrough(tmp, t.path);
    return;
  }
  if (::rename(tmp.c_str(), t.path.c_str()) != 0) {
    const int error = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw MakeInputError(target, "cannot write output (" + SystemReason(error, "rename failed") + ")");
  }
  // The rename itself, on disk (where the file system gives folders an fsync).
  const fs::path parent = fs::path(t.path).parent_path();
  const int dir = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

/// A finished temporary made durable before it replaces its target: its
/// bytes on disk (fsync; a full disk shows here at the latest) and the mode
/// and owner of the file it replaces.
void FinishTemporary(const std::string& tmp, const std::string& target) {
  const OutputTarget t = ResolveOutput(target);
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) WriteFailed(target, errno);
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int error = errno;
    ::close(fd);
    std::error_code ec;
    fs::remove(tmp, ec);
    WriteFailed(target, error);
  }
  if (t.exists) {
    if (::geteuid() == 0 && ::fchown(fd, t.uid, t.gid) != 0) {
      // Kept by the new file's owner: the mode still follows.
    }
    ::fchmod(fd, t.mode);
  }
  ::close(fd);
}

/// A hard link (or, where links are refused, a copy) of an existing
/// regular target, to put back should a later rename of the same commit
/// fail.
std::string Backup(const std::string& target) {
  std::error_code ec;
  const OutputTarget t = ResolveOutput(target);
  if (!t.exists) return "";
  const fs::path p(t.path);
  std::random_device rd;
  const std::string backup =
      (p.parent_path() / ("." + p.filename().string() + ".old" + std::to_string(::getpid()) + "_" +
                          std::to_string(rd() % 1000000)))
          .string();
  if (::link(t.path.c_str(), backup.c_str()) == 0) return backup;
  if (fs::copy_file(t.path, backup, ec) && !ec) return backup;
  return "";
}

void RecordCreatedFolders(const std::vector<fs::path>& folders) {
  if (!g_open) return;
  g_open->created.insert(g_open->created.end(), folders.begin(), folders.end());
  for (const fs::path& f : folders) g_open->created_registered.push_back(std::make_unique<TemporaryFolder>(f.string()));
}

}  // namespace

OutputTransaction::OutputTransaction() {
  if (g_open) throw std::logic_error("an output transaction is already open");
  g_open = new Transaction();
}

OutputTransaction::~OutputTransaction() {
  if (!g_open) return;
  std::error_code ec;
  for (const Pending& p : g_open->pending) fs::remove(p.tmp, ec);
  // Folders this transaction made, deepest first, where they stayed empty.
  for (auto it = g_open->created.rbegin(); it != g_open->created.rend(); ++it)
    if (fs::is_empty(*it, ec)) fs::remove(*it, ec);
  delete g_open;
  g_open = nullptr;
}

void OutputTransaction::Commit() {
  if (!g_open) return;
  // Nothing is renamed unless every target may be written.
  for (const Pending& p : g_open->pending) RefuseInputTarget(p.target);
  std::vector<Pending> pending = std::move(g_open->pending);
  g_open->pending.clear();
  const DeferCleanupSignal all_or_none;  // a signal now is taken once every output is in place
  std::vector<std::string> backups;
  std::vector<std::unique_ptr<TemporaryPath>> registered;
  std::size_t done = 0;
  try {
    for (; done < pending.size(); ++done) {
      backups.push_back(Backup(pending[done].target));
      if (!backups.back().empty()) registered.push_back(std::make_unique<TemporaryPath>(backups.back()));
      RenameNow(pending[done].tmp, pending[done].target);
    }
  } catch (...) {
    // All or none: the outputs renamed so far go back to what they were.
    std::error_code ec;
    for (std::size_t k = 0; k < done; ++k) {
      const OutputTarget t = ResolveOutput(pending[k].target);
      if (t.through) continue;  // written through: nothing to put back
      if (!backups[k].empty())
        fs::rename(backups[k], t.path, ec);
      else
        fs::remove(t.path, ec);
    }
    if (done < backups.size() && !backups[done].empty()) fs::remove(backups[done], ec);
    for (std::size_t k = done + 1; k < pending.size(); ++k) fs::remove(pending[k].tmp, ec);
    pending.clear();
    throw;
  }
  std::error_code ec;
  for (const std::string& b : backups)
    if (!b.empty()) fs::remove(b, ec);
  delete g_open;
  g_open = nullptr;
}

void PlaceOutput(const std::string& tmp, const std::string& target) {
  FinishTemporary(tmp, target);
  if (g_open && !g_write_now) {
    for (Pending& p : g_open->pending)
      if (p.target == target) {  // written again: the newer one stands
        std::error_code ec;
        fs::remove(p.tmp, ec);
        p.tmp = tmp;
        p.registered = std::make_unique<TemporaryPath>(tmp);
        return;
      }
    g_open->pending.push_back({tmp, target, std::make_unique<TemporaryPath>(tmp)});
    return;
  }
  RenameNow(tmp, target);
}

bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t put = ::write(fd, data, size);
    if (put < 0 && errno == EINTR) continue;
    if (put < 0) return false;
    if (put == 0) {
      errno = ENOSPC;
      return false;
    }
    data += put;
    size -= static_cast<std::size_t>(put);
  }
  return true;
}

void WriteFileAtomically(const std::string& path, const std::function<void(const std::string&)>& writer) {
  // The temporary goes beside the file it replaces (a link's target), or
  // into the system's temporary folder for a device, FIFO or socket.
  const OutputTarget t = ResolveOutput(path);
  const fs::path target(t.path);
  const fs::path parent = t.through ? fs::temp_directory_path() : target.parent_path();
  if (!parent.empty() && !t.through) EnsureDirectory(parent.string());
  std::random_device rd;
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += '_';
  name += std::to_string(rd() % 1000000);
  const std::string tmp = (parent / name).string();
  const TemporaryPath registered(tmp);
  try {
    writer(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  PlaceOutput(tmp, path);
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) WriteFailed(path, errno);
    if (!WriteAll(fd, text.data(), text.size())) {
      const int error = errno;
      ::close(fd);
      WriteFailed(path, error);
    }
    if (::close(fd) != 0 && errno != EINTR) WriteFailed(path, errno);
  });
}

void WriteTextNow(const std::string& path, const std::string& text) {
  g_write_now = true;
  try {
    WriteTextAtomically(path, text);
  } catch (...) {
    g_write_now = false;
    throw;
  }
  g_write_now = false;
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& path) {
  std::string key = "(top level)";
  // The keys of each open object: a key given twice is refused, as YAML's
  // are, rather than the last one silently winning.
  std::vector<std::set<std::string>> open;
  std::vector<std::string> where;
  const nlohmann::json::parser_callback_t track = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      open.emplace_back();
      where.push_back(key);
    } else if (event == Event::object_end && !open.empty()) {
      open.pop_back();
      where.pop_back();
    } else if (event == Event::key) {
      key = parsed.get<std::string>();
      if (!open.empty() && !open.back().insert(key).second) {
        std::string path_of_key;
        for (std::size_t k = 1; k < where.size(); ++k) path_of_key += where[k] + ".";
        throw MakeInputError(path, "key '" + path_of_key + key + "' is given twice; give it once");
      }
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, track);
  } catch (const nlohmann::json::parse_error& e) {
    throw MakeInputError(path, std::string("JSON syntax error: ") + e.what());
  } catch (const nlohmann::json::exception& e) {  // a number beyond a double
    throw MakeInputError(path, key + ": a number out of range (beyond a double): " + e.what());
  }
}

int CsvTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

std::string CsvTable::HeaderList() const {
  std::string s;
  for (std::size_t i = 0; i < header.size(); ++i) s += (i ? ", " : "") + header[i];
  return s;
}

namespace {

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '"')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '"')) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(Trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

CsvTable ParseCsv(const std::string& text, const std::string& path) {
  CsvTable table;
  std::istringstream in(text);
  std::string line;
  long lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!have_header) {
      if (Trim(line).empty()) continue;
      if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
      table.header = SplitFields(line);
      for (std::size_t i = 0; i < table.header.size(); ++i) {
        const std::string& h = table.header[i];
        if (h.empty())
          throw MakeInputError(path, "line " + std::to_string(lineno) + ": empty column name in the header");
        if (std::find(table.header.begin(), table.header.begin() + static_cast<long>(i), h) !=
            table.header.begin() + static_cast<long>(i))
          throw MakeInputError(path, "line " + std::to_string(lineno) + ": column '" + h +
                                         "' appears twice in the header");
      }
      have_header = true;
      continue;
    }
    if (Trim(line).empty()) throw MakeInputError(path, "line " + std::to_string(lineno) + ": empty row");
    const std::vector<std::string> fields = SplitFields(line);
    if (fields.size() != table.header.size())
      throw MakeInputError(path, "line " + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
                                     " fields, the header has " + std::to_string(table.header.size()));
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string& f = fields[i];
      double v = 0.0;
      if (!ParseNumber(f, &v))
        throw MakeInputError(path, "line " + std::to_string(lineno) + ", column '" + table.header[i] +
                                       "': not a number ('" + f + "')");
      if (!std::isfinite(v))
        throw MakeInputError(path, "line " + std::to_string(lineno) + ", column '" + table.header[i] +
                                       "': NaN or infinite value");
      row[i] = v;
    }
    table.rows.push_back(std::move(row));
    table.line.push_back(lineno);
  }
  if (!have_header) throw MakeInputError(path, "empty file: expected a header row and data rows");
  return table;
}

CsvTable ReadCsv(const std::string& path, const std::string& what) {
  return ParseCsv(ReadTextFile(path, what), path);
}

ScratchFolder::ScratchFolder(const std::string& stem) {
  namespace fs = std::filesystem;
  path_ = (fs::temp_directory_path() / ("asmc-" + stem + ".XXXXXX")).string();
  if (!mkdtemp(path_.data()))
    throw InputError("cannot make a scratch folder under " + fs::temp_directory_path().string() + ": " +
                     std::strerror(errno));
}

ScratchFolder::~ScratchFolder() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace asmc::app
