#pragma once
/// Files: atomic writes (temporary file in the same folder, then rename),
/// reading whole files, and small CSV tables.

#include <functional>
#include <string>
#include <vector>

namespace asmc::app {

/// Reads a whole file; throws InputError naming `what` and the path.
std::string ReadTextFile(const std::string& path, const std::string& what);

/// Writes through a temporary file in the target's folder, then renames it
/// over the target, so readers never see a half-written file. The writer
/// gets the temporary path. Creates missing parent folders.
void WriteFileAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& writer);
void WriteTextAtomically(const std::string& path, const std::string& text);

/// Creates a folder and its parents; throws InputError when it cannot.
void EnsureDirectory(const std::string& path);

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

}  // namespace asmc::app
