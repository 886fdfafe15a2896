#include "railvib/io/atomic_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "railvib/core/atomic_file.hpp"
#include "railvib/core/error.hpp"

namespace railvib::io {

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError("'" + path.string() + "' is a directory; give a file name such as '" +
                      (path / "out.csv").string() + "'");
  railvib::WriteFileAtomic(path, content);  // core/atomic_file.hpp: temp file + rename
}

std::string ReadTextFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  // Input files are presets and CSV tables: refuse directories, devices and
  // anything too large to be one (a guard against reading forever).
  constexpr std::uintmax_t kMaxInputBytes = 256u << 20;  // 256 MiB
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError("'" + path.string() + "' is a directory, not a file");
  if (!fs::is_regular_file(path, ec)) throw ConfigError("cannot read file '" + path.string() + "' (missing or not a regular file)");
  if (fs::file_size(path, ec) > kMaxInputBytes)
    throw ConfigError("file '" + path.string() + "' is larger than 256 MiB; not a preset or table railvib reads");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read file '" + path.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace railvib::io
