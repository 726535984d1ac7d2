#pragma once
/// Files: atomic writes (temporary file in the same folder, then rename),
/// reading whole files, and small CSV tables.

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace asmc::app {

/// The largest input file read (scenario, gains, params, checkpoint, log).
inline constexpr unsigned long long kMaxInputBytes = 512ULL << 20;

/// How a command uses a file it reads: an input is never written over; a
/// file the command reads back and then replaces (a checkpoint on
/// --resume) is an output as well.
enum class InputUse { kInput, kRewritten };

/// Reads a whole regular file of at most kMaxInputBytes; throws InputError
/// naming `what` and the path (a folder, a device or pipe, a larger file,
/// a file that cannot be read). The file becomes one of the process's
/// inputs: no output may replace it (CheckOutputs), checked here against
/// the outputs already declared and again at every write.
std::string ReadTextFile(const std::string& path, const std::string& what, InputUse use = InputUse::kInput);

/// Documents held in memory under names, such as a Python dict given as a
/// scenario ("<scenario dict>"): while one is alive, ReadTextFile of such a
/// name, in the thread that made it, returns its text, and no file is read
/// or written. The names are the caller's; choose names no path has.
class InlineDocuments {
 public:
  explicit InlineDocuments(std::map<std::string, std::string> documents);
  ~InlineDocuments();
  InlineDocuments(const InlineDocuments&) = delete;
  InlineDocuments& operator=(const InlineDocuments&) = delete;
  /// The text of `name` in this thread's documents, or null.
  static const std::string* Find(const std::string& name);

 private:
  std::map<std::string, std::string> documents_;
  const InlineDocuments* outer_;
};

/// Writes through a temporary file in the target's folder, then renames it
/// over the target, so readers never see a half-written file. The writer
/// gets the temporary path. Creates missing parent folders. While an
/// OutputTransaction is open the rename waits for its Commit.
void WriteFileAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& writer);
void WriteTextAtomically(const std::string& path, const std::string& text);
/// Writes the whole buffer to `fd` (again after EINTR); false with errno
/// set when it cannot.
bool WriteAll(int fd, const char* data, std::size_t size);
/// Renames a finished temporary over its target now, or at the open
/// transaction's Commit. Throws InputError naming the target.
void PlaceOutput(const std::string& tmp, const std::string& target);

/// All of a command's outputs, or none: while one is open, every finished
/// output waits as a temporary; Commit renames them all, and a transaction
/// that ends without Commit (an error) removes them. A signal removes them
/// too (app/cleanup.h). One per process at a time.
class OutputTransaction {
 public:
  OutputTransaction();
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  void Commit();
};

/// Writes now, whatever transaction is open: for a checkpoint, which must
/// exist should the job be killed.
void WriteTextNow(const std::string& path, const std::string& text);

/// Creates a folder and its parents; throws InputError when it cannot.
void EnsureDirectory(const std::string& path);

/// One output a command will write: a file, or a folder of files.
struct OutputPath {
  OutputPath() = default;
  OutputPath(std::string flag_name, std::string target, bool is_folder = false,
             std::vector<std::string> folder_extensions = {".png", ".svg"}, std::string implied = {})
      : flag(std::move(flag_name)),
        path(std::move(target)),
        folder(is_folder),
        extensions(std::move(folder_extensions)),
        implied_by(std::move(implied)) {}
  std::string flag;  ///< "--out", "--metrics", ...
  std::string path;  ///< empty: not asked for
  bool folder = false;
  /// A folder's files, by extension: an input inside the folder with one
  /// of them could be written over.
  std::vector<std::string> extensions = {".png", ".svg"};
  /// For a file the command writes beside another (a trace beside --out):
  /// the path given to `flag`, from which `path` follows.
  std::string implied_by;
};
/// One input a command names: a file it reads now or later.
struct InputPath {
  std::string flag;  ///< "--scenario", "--gains", "the log argument", ...
  std::string path;  ///< empty: not given
};
/// Checks every output before any work, so a job never fails at its end
/// on a path and never destroys an input: a file is not a folder (a
/// folder is not a file), its folder exists or can be made and is
/// writable, no two outputs share a path, and no output is an input
/// (`inputs`, and every file read so far) after resolving symbolic links
/// and "..", or by device and inode where both exist. The outputs stay
/// declared for the rest of the process: an input read later that is one
/// of them is refused when it is read. Throws InputError naming both
/// flags.
void CheckOutputs(const std::vector<OutputPath>& outputs, const std::vector<InputPath>& inputs = {});

/// Whether two paths lead to the same file (symbolic links and ".."
/// resolved; device and inode where both exist).
bool IsSameFile(const std::string& a, const std::string& b);

/// Parses the JSON text read from `path`: a syntax error names the
/// position, a number beyond a double (1e400) names its key; both are
/// InputErrors naming the file.
nlohmann::json ParseJsonText(const std::string& text, const std::string& path);

/// A CSV table of numbers with a header row.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;      ///< row-major, one per data line
  std::vector<long> line;                     ///< source line number of each row (1-based)
  int Column(const std::string& name) const;  ///< -1 when absent
  std::string HeaderList() const;             ///< "a, b, c"
};

/// Parses numeric CSV text. Empty fields, text that is not a number, NaN
/// and rows of the wrong width are errors naming the file and line.
CsvTable ParseCsv(const std::string& text, const std::string& path);
CsvTable ReadCsv(const std::string& path, const std::string& what);

/// A folder of its own under the system's temporary folder ("asmc-STEM.XXXXXX"),
/// removed with all it holds when the object goes; InputError when it
/// cannot be made.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& stem);
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace asmc::app
