#include "railvib/io/atomic_file.hpp"

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "railvib/core/error.hpp"

namespace railvib::io {

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw ConfigError("'" + path.string() + "' is a directory; give a file name such as '" +
                      (path / "out.csv").string() + "'");
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + parent.string() + "': " + ec.message());
  std::string tmp_name = ".";  // built piecewise: "." + std::string trips GCC 12's -Wrestrict false positive
  tmp_name += path.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  const fs::path tmp = parent / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw std::runtime_error("write failed for '" + path.string() + "' (disk full?)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                             "': " + ec.message());
  }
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
