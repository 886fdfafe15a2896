// io/directory_store.hpp: the physics' store of reusable tables on a directory
// (core/blob_store.hpp): round trip, atomic writes, misses, failures that are not
// errors, and the cache directory from the environment.
#include <catch2/catch.hpp>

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
