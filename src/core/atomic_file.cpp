#include "railvib/core/atomic_file.hpp"

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace railvib {

void ProduceFileAtomic(const std::filesystem::path& path,
                       const std::function<void(const std::filesystem::path& tmp)>& produce) {
  namespace fs = std::filesystem;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + parent.string() + "': " + ec.message());
  // Unique within the process too (threads may write at once): pid and a counter.
  static std::atomic<unsigned> counter{0};
  std::string tmp_name = ".";  // built piecewise: "." + std::string trips GCC 12's -Wrestrict false positive
  tmp_name += path.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  tmp_name += '.';
  tmp_name += std::to_string(counter++);
  tmp_name += path.extension().string();
  const fs::path tmp = parent / tmp_name;
  try {
    produce(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
  }
}

void WriteFileAtomicWith(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  ProduceFileAtomic(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    write(out);  // its exception propagates; ProduceFileAtomic removes the file
    out.flush();
    if (!out) throw std::runtime_error("write failed for '" + path.string() + "' (disk full?)");
  });
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  WriteFileAtomicWith(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

}  // namespace railvib
