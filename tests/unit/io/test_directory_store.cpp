// io/directory_store.hpp: the physics' store of reusable tables on a directory
// (core/blob_store.hpp): round trip, atomic writes, misses, failures that are not
// errors, and the cache directory from the environment.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "railvib/io/directory_store.hpp"

using namespace railvib;
namespace fs = std::filesystem;

namespace {
fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("railvib_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}
}  // namespace

TEST_CASE("Directory store: a saved blob loads back bit for bit, atomically", "[io][store]") {
  const fs::path dir = FreshDir("store");  // not there yet: Save creates it
  const io::DirectoryStore store(dir.string());
  CHECK(store.Where() == dir.string());
  CHECK_FALSE(store.Load("greens-0000000000000001.bin"));  // a miss, not an error
  std::vector<char> bytes(100000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 131 % 251);
  REQUIRE(store.Save("greens-0000000000000001.bin", bytes));
  const auto blob = store.Load("greens-0000000000000001.bin");
  REQUIRE(blob);
  REQUIRE(blob->size() == bytes.size());
  CHECK(std::equal(bytes.begin(), bytes.end(), blob->data()));
  // One file, the blob's: no temporary file is left behind.
  int num_files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK(e.path().filename() == "greens-0000000000000001.bin");
    ++num_files;
  }
  CHECK(num_files == 1);
  CHECK(store.PathOf("x.bin") == (dir / "x.bin").string());
  // A newer blob renamed over the name leaves the mapping of the older one intact.
  const std::vector<char> newer(10, 'n');
  REQUIRE(store.Save("greens-0000000000000001.bin", newer));
  CHECK(std::equal(bytes.begin(), bytes.end(), blob->data()));
  CHECK(store.Load("greens-0000000000000001.bin")->size() == newer.size());
  fs::remove_all(dir);
}

TEST_CASE("Directory store: a store that cannot be written fails quietly", "[io][store]") {
  const fs::path file = FreshDir("store_file");
  std::ofstream(file) << "a file, not a directory";
  const io::DirectoryStore store((file / "sub").string());
  CHECK_FALSE(store.Save("a.bin", std::vector<char>(8, 'a')));
  CHECK_FALSE(store.Load("a.bin"));
  fs::remove(file);
}

TEST_CASE("Cache directory: RAILVIB_CACHE_DIR overrides XDG_CACHE_HOME, then HOME", "[io][store]") {
  const char* saved = std::getenv("RAILVIB_CACHE_DIR");
  const std::string saved_dir = saved ? saved : "";
  ::setenv("RAILVIB_CACHE_DIR", "/tmp/rv_a", 1);
  ::setenv("XDG_CACHE_HOME", "/tmp/rv_x", 1);
  CHECK(io::DefaultCacheDir() == "/tmp/rv_a");
  const io::CacheDirectoryStore env_store;
  CHECK(env_store.Where() == "/tmp/rv_a");  // read at each use
  ::unsetenv("RAILVIB_CACHE_DIR");
  CHECK(io::DefaultCacheDir() == "/tmp/rv_x/railvib");
  CHECK(env_store.Where() == "/tmp/rv_x/railvib");
  ::unsetenv("XDG_CACHE_HOME");
  if (std::getenv("HOME")) CHECK(io::DefaultCacheDir() == std::string(std::getenv("HOME")) + "/.cache/railvib");
  if (saved) ::setenv("RAILVIB_CACHE_DIR", saved_dir.c_str(), 1);
}

TEST_CASE("The default store: installed by the program, absent until then", "[io][store]") {
  const auto before = DefaultBlobStore();  // the test binaries install one (tests/support/default_store.cpp)
  REQUIRE(before);
  SetDefaultBlobStore(nullptr);
  CHECK_FALSE(DefaultBlobStore());
  io::InstallDefaultStore();
  REQUIRE(DefaultBlobStore());
  CHECK(DefaultBlobStore()->Where() == io::DefaultCacheDir());
  SetDefaultBlobStore(before);
}

TEST_CASE("Directory store: past its size limit the least recently used files go", "[io][store][limit]") {
  const fs::path dir = FreshDir("store_limit");
  constexpr std::uint64_t kLimit = 3000;  // [bytes]: three of the 1000-byte blobs below
  const io::DirectoryStore store(dir.string(), kLimit);
  const std::vector<char> blob(1000, 'b');
  const std::string a = "greens-000000000000000a.bin", b = "transfer-000000000000000b.bin",
                    c = "greens-000000000000000c.bin", d = "transfer-000000000000000d.bin";
  // a, b, c written an hour, 50 and 40 minutes ago; then a is read (a use: it is the newest).
  const auto now = fs::file_time_type::clock::now();
  REQUIRE(store.Save(a, blob));
  REQUIRE(store.Save(b, blob));
  REQUIRE(store.Save(c, blob));
  fs::last_write_time(dir / a, now - std::chrono::minutes(60));
  fs::last_write_time(dir / b, now - std::chrono::minutes(50));
  fs::last_write_time(dir / c, now - std::chrono::minutes(40));
  // Not the store's files: neither counted nor removed, however large or old.
  std::ofstream(dir / "notes.txt") << std::string(5000, 'n');
  std::ofstream(dir / "greens-XYZ.bin") << std::string(5000, 'x');
  fs::last_write_time(dir / "notes.txt", now - std::chrono::hours(100));
  CHECK(store.Load(a));
  CHECK(fs::exists(dir / b));  // 3000 bytes: at the limit, nothing removed yet
  // d takes the store to 4000 bytes: the least recently used go down to 80 % (2400): b, c.
  REQUIRE(store.Save(d, blob));
  CHECK(fs::exists(dir / a));
  CHECK_FALSE(fs::exists(dir / b));
  CHECK_FALSE(fs::exists(dir / c));
  CHECK(fs::exists(dir / d));
  CHECK(fs::exists(dir / "notes.txt"));
  CHECK(fs::exists(dir / "greens-XYZ.bin"));
  // The file just written stays even when it alone is above the limit.
  REQUIRE(store.Save(c, std::vector<char>(4000, 'c')));
  CHECK(fs::exists(dir / c));
  CHECK_FALSE(fs::exists(dir / a));
  CHECK_FALSE(fs::exists(dir / d));
  fs::remove_all(dir);
}

TEST_CASE("Directory store: the store's file names and the cache limit from the environment", "[io][store][limit]") {
  CHECK(io::IsStoreFile("greens-0123456789abcdef.bin"));
  CHECK(io::IsStoreFile("transfer-0000000000000000.bin"));
  CHECK_FALSE(io::IsStoreFile("greens-0123456789ABCDEF.bin"));
  CHECK_FALSE(io::IsStoreFile("greens-0123456789abcde.bin"));
  CHECK_FALSE(io::IsStoreFile(".greens-0123456789abcdef.bin.tmp.1.0"));
  CHECK_FALSE(io::IsStoreFile("-0123456789abcdef.bin"));
  CHECK_FALSE(io::IsStoreFile("notes.txt"));
  constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
  ::unsetenv("RAILVIB_CACHE_MAX_GB");
  CHECK(io::CacheSizeLimit() == static_cast<std::uint64_t>(io::kDefaultCacheLimitGiB * kGiB));
  ::setenv("RAILVIB_CACHE_MAX_GB", "0.5", 1);
  CHECK(io::CacheSizeLimit() == static_cast<std::uint64_t>(0.5 * kGiB));
  ::setenv("RAILVIB_CACHE_MAX_GB", "0", 1);
  CHECK(io::CacheSizeLimit() == 0);  // no limit
  for (const char* bad : {"-1", "ten", "5GB", "nan"}) {
    ::setenv("RAILVIB_CACHE_MAX_GB", bad, 1);
    CHECK_THROWS_WITH(io::CacheSizeLimit(), Catch::Contains("RAILVIB_CACHE_MAX_GB = '" + std::string(bad) + "'") &&
                                                Catch::Contains("[0, 1e6]"));
  }
  ::unsetenv("RAILVIB_CACHE_MAX_GB");
}
