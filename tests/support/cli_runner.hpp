// Runs the `railvib` binary (RAILVIB_BINARY, tests/CMakeLists.txt) as a user or a
// batch job would, for the CLI tests: each TempDir is a fresh directory with a
// private RAILVIB_CACHE_DIR, so nothing outside it is read or written; each run
// gets its own stdout/stderr files.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace railvib::test {

namespace fs = std::filesystem;


struct Run {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
  std::string output() const { return out + err; }  // both, for a message wherever it went
};

inline std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh directory per test case, removed at the end.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("railvib_cli_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_ / "cache");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

  Run RunCli(const std::string& args) const {
    const fs::path out = path_ / "stdout.txt", err = path_ / "stderr.txt";
    const std::string cmd = "RAILVIB_CACHE_DIR='" + (path_ / "cache").string() + "' '" RAILVIB_BINARY "' " + args +
                            " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    REQUIRE(status != -1);
    // A signal (a crash, a sanitizer abort) is not an exit code: report it as 128 + signal.
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    Run r{code, ReadFile(out), ReadFile(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

 private:
  fs::path path_;
};

inline bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A JSON document with "nan" or "inf" is not JSON, and a screening that gives them is broken.
inline bool HasNonFinite(const std::string& text) {
  return Contains(text, "nan") || Contains(text, "NaN") || Contains(text, "inf");
}


}  // namespace railvib::test
