#include "cli/file_io.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "cli/cleanup.h"
#include "cli/errors.h"

namespace asmc::app {

namespace fs = std::filesystem;

std::string ReadTextFile(const std::string& path, const std::string& what) {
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, "cannot read " + what + " (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw MakeInputError(path, "error while reading " + what);
  return ss.str();
}

void EnsureDirectory(const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    throw MakeInputError(path, "cannot create folder (" + ec.message() + ")");
}

void CheckOutputs(const std::vector<OutputPath>& outputs) {
  std::vector<std::pair<fs::path, std::string>> seen;
  for (const OutputPath& o : outputs) {
    if (o.path.empty()) continue;
    std::error_code ec;
    const fs::path target = fs::absolute(o.path, ec).lexically_normal();
    for (const auto& [other, flag] : seen)
      if (other == target)
        throw InputError(o.flag + ": '" + o.path + "' is also the path of " + flag + "; give each output its own");
    seen.emplace_back(target, o.flag);
    const fs::file_status st = fs::status(target, ec);
    if (o.folder && fs::exists(st) && !fs::is_directory(st))
      throw InputError(o.flag + ": '" + o.path + "' is a file; a folder of figures is written here");
    if (!o.folder && fs::is_directory(st))
      throw InputError(o.flag + ": '" + o.path + "' is a folder; give a file name");
    // The nearest existing folder must be one we may write into.
    fs::path dir = o.folder ? target : target.parent_path();
    while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec))
      throw InputError(o.flag + ": '" + o.path + "': '" + dir.string() + "' is a file, not a folder");
    if (::access(dir.c_str(), W_OK) != 0)
      throw InputError(o.flag + ": '" + o.path + "': cannot write into '" + dir.string() + "' (" +
                       std::strerror(errno) + ")");
  }
}

namespace {

struct Pending {
  std::string tmp, target;
  std::unique_ptr<TemporaryPath> registered;
};

/// The open transaction's finished outputs; null when none is open.
std::vector<Pending>* g_pending = nullptr;
bool g_write_now = false;

void RenameNow(const std::string& tmp, const std::string& target) {
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw MakeInputError(target, "cannot write output (" + ec.message() + ")");
  }
}

}  // namespace

OutputTransaction::OutputTransaction() {
  if (g_pending) throw std::logic_error("an output transaction is already open");
  g_pending = new std::vector<Pending>();
}

OutputTransaction::~OutputTransaction() {
  if (!g_pending) return;
  for (const Pending& p : *g_pending) {
    std::error_code ec;
    fs::remove(p.tmp, ec);
  }
  delete g_pending;
  g_pending = nullptr;
}

void OutputTransaction::Commit() {
  if (!g_pending) return;
  std::vector<Pending> pending = std::move(*g_pending);
  delete g_pending;
  g_pending = nullptr;
  std::size_t done = 0;
  try {
    for (; done < pending.size(); ++done) RenameNow(pending[done].tmp, pending[done].target);
  } catch (...) {
    for (std::size_t k = done + 1; k < pending.size(); ++k) {
      std::error_code ec;
      fs::remove(pending[k].tmp, ec);
    }
    throw;
  }
}

void PlaceOutput(const std::string& tmp, const std::string& target) {
  if (g_pending && !g_write_now) {
    for (Pending& p : *g_pending)
      if (p.target == target) {  // written again: the newer one stands
        std::error_code ec;
        fs::remove(p.tmp, ec);
        p.tmp = tmp;
        p.registered = std::make_unique<TemporaryPath>(tmp);
        return;
      }
    g_pending->push_back({tmp, target, std::make_unique<TemporaryPath>(tmp)});
    return;
  }
  RenameNow(tmp, target);
}

void WriteFileAtomically(const std::string& path, const std::function<void(const std::string&)>& writer) {
  const fs::path target(path);
  const fs::path parent = target.parent_path();
  if (!parent.empty()) EnsureDirectory(parent.string());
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
  PlaceOutput(tmp, target.string());
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw MakeInputError(path, std::string("cannot write output (") + std::strerror(errno) + ")");
    errno = 0;
    out << text;
    out.flush();
    if (!out)
      throw MakeInputError(path, std::string("cannot write output (") +
                                     (errno ? std::strerror(errno) : "write failed") + ")");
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
  const nlohmann::json::parser_callback_t track = [&key](int, nlohmann::json::parse_event_t event,
                                                         nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::key) key = parsed.get<std::string>();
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
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size())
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

}  // namespace asmc::app
