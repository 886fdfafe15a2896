// Runs the `railvib` binary (RAILVIB_BINARY, tests/CMakeLists.txt) as a user or a
// batch job would, for the CLI tests: each TempDir is a fresh directory with a
// private RAILVIB_CACHE_DIR, so nothing outside it is read or written; each run
// gets its own stdout/stderr files.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <cctype>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace railvib::test {

namespace fs = std::filesystem;


struct Run {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
  long peak_rss_kb = -1;  // RunCliMeasured: the run's peak resident memory [KiB]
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

  Run RunCli(const std::string& args) const { return RunCliWithEnv("", args); }

  // `env`: extra "NAME='value'" assignments, after (so overriding) the private cache's.
  Run RunCliWithEnv(const std::string& env, const std::string& args) const {
    const int status = std::system(Command(env, args).c_str());
    REQUIRE(status != -1);
    return Collect(status);
  }

  // RunCli, and the run's peak resident memory: measured in a child process of its own
  // (getrusage of its children), so that no other run of this test process counts.
  Run RunCliMeasured(const std::string& args) const {
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::close(fds[0]);
      long result[2] = {std::system(Command("", args).c_str()), -1};
      struct rusage usage {};
      if (::getrusage(RUSAGE_CHILDREN, &usage) == 0) result[1] = usage.ru_maxrss;
      const ssize_t written = ::write(fds[1], result, sizeof result);
      ::_exit(written == static_cast<ssize_t>(sizeof result) ? 0 : 1);
    }
    ::close(fds[1]);
    long result[2] = {-1, -1};
    const ssize_t got = ::read(fds[0], result, sizeof result);
    ::close(fds[0]);
    int child = 0;
    ::waitpid(pid, &child, 0);
    REQUIRE(got == static_cast<ssize_t>(sizeof result));
    REQUIRE(result[0] != -1);
    Run r = Collect(static_cast<int>(result[0]));
    r.peak_rss_kb = result[1];
    return r;
  }

 private:
  std::string Command(const std::string& env, const std::string& args) const {
    const fs::path out = path_ / "stdout.txt", err = path_ / "stderr.txt";
    return "RAILVIB_CACHE_DIR='" + (path_ / "cache").string() + "' " + env + " '" RAILVIB_BINARY "' " + args +
           " > '" + out.string() + "' 2> '" + err.string() + "'";
  }

  Run Collect(int status) const {
    const fs::path out = path_ / "stdout.txt", err = path_ / "stderr.txt";
    // A signal (a crash, a sanitizer abort) is not an exit code: report it as 128 + signal.
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    Run r{code, ReadFile(out), ReadFile(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  fs::path path_;
};

inline bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The first line of a text (a message's headline), without its newline.
inline std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

// Number of lines (newline-terminated, or a last one without).
inline std::size_t NumLines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

inline bool StartsWith(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

// The entries of a directory (none if it does not exist).
inline std::size_t NumEntries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// A JSON document with "nan" or "inf" is not JSON, and a screening that gives them is broken.
/// Whether a printed number is not finite: a token nan, inf (any case, signed, as printf
/// and streams write them) that is not part of a word (dominant_frequency_hz, info).
inline bool HasNonFinite(const std::string& text) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* token : {"nan", "inf"}) {
    for (std::size_t at = lower.find(token); at != std::string::npos; at = lower.find(token, at + 1)) {
      const std::size_t end = at + 3;
      const bool starts = at == 0 || !word(lower[at - 1]);
      const bool ends = end == lower.size() || !word(lower[end]) || lower.compare(end, 5, "inity") == 0;
      if (starts && ends) return true;
    }
  }
  return false;
}


}  // namespace railvib::test
