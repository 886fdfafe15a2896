// The atomic write (core/atomic_file.hpp): the whole content or nothing, never a partial
// file or a left-over temporary.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "railvib/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {
struct Dir {
  fs::path path = fs::temp_directory_path() / ("railvib_atomic_test_" + std::to_string(::getpid()));
  Dir() { fs::remove_all(path); }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::size_t Count() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(path)) ++n;
    return n;
  }
};

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("atomic write: the content arrives whole, in a directory it creates", "[core][atomic_file]") {
  const Dir d;
  const fs::path target = d.path / "sub" / "out.csv";
  const std::string content(100000, 'x');
  railvib::WriteFileAtomic(target, content);
  CHECK(Read(target) == content);
  CHECK(fs::directory_iterator(target.parent_path())->path() == target);  // the only file: no temporary left
  railvib::WriteFileAtomic(target, "second");
  CHECK(Read(target) == "second");
}

TEST_CASE("atomic write: a writer that throws leaves the old file and no partial one", "[core][atomic_file]") {
  const Dir d;
  const fs::path target = d.path / "table.csv";
  railvib::WriteFileAtomic(target, "old content\n");
  REQUIRE(d.Count() == 1);
  auto half_then_throw = [](std::ostream& out) {
    out << std::string(50000, 'y');
    out.flush();  // part of it is on disk already
    throw std::runtime_error("writer failed");
  };
  CHECK_THROWS_WITH(railvib::WriteFileAtomicWith(target, half_then_throw), "writer failed");
  CHECK(Read(target) == "old content\n");
  CHECK(d.Count() == 1);  // the temporary file is gone

  const fs::path fresh = d.path / "fresh.csv";
  CHECK_THROWS_WITH(railvib::WriteFileAtomicWith(fresh, half_then_throw), "writer failed");
  CHECK_FALSE(fs::exists(fresh));
  CHECK(d.Count() == 1);
}

TEST_CASE("atomic write: a target that cannot be renamed over throws and leaves no temporary", "[core][atomic_file]") {
  const Dir d;
  const fs::path target = d.path / "occupied";
  fs::create_directories(target / "inside");  // a non-empty directory: rename fails
  CHECK_THROWS_AS(railvib::WriteFileAtomic(target, "x"), std::runtime_error);
  CHECK(d.Count() == 1);
  CHECK(fs::is_directory(target / "inside"));
}

TEST_CASE("atomic produce: a writer given a path gets a temporary with the target's extension",
          "[core][atomic_file]") {
  // As a plot's gnuplot writes its image (io/plot.cpp): the temporary keeps .png, it is
  // renamed over the target when the writer returns, and removed if the writer throws.
  const Dir d;
  const fs::path target = d.path / "figure.png";
  fs::path seen;
  railvib::ProduceFileAtomic(target, [&](const fs::path& tmp) {
    seen = tmp;
    CHECK(tmp.parent_path() == target.parent_path());
    CHECK(tmp.extension() == ".png");
    CHECK(tmp.filename().string().rfind(".figure.png.tmp.", 0) == 0);
    std::ofstream(tmp) << "image";
  });
  CHECK(Read(target) == "image");
  CHECK_FALSE(fs::exists(seen));
  CHECK(d.Count() == 1);
  CHECK_THROWS_WITH(railvib::ProduceFileAtomic(target,
                                               [&](const fs::path& tmp) {
                                                 std::ofstream(tmp) << "half";
                                                 throw std::runtime_error("writer failed");
                                               }),
                    "writer failed");
  CHECK(Read(target) == "image");
  CHECK(d.Count() == 1);
}
