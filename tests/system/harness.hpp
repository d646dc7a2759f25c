#pragma once
// The system suite's harness: runs the built `touchaffect` binary as a user would, in its own
// process group, with a time limit and an address-space limit, and checks the command-line
// contract on what it did:
//   - a failure is one clear error line on stderr (CLI11's usage errors may add its
//     "Run with --help" hint), exit code 1 or 2, never a signal, a hang or a runaway allocation;
//   - nothing the user had is changed (`Snapshot` of the inputs before and after);
//   - no partial output is left behind (no new file in the output directory).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace ta::system_test {
namespace fs = std::filesystem;

struct Limits {
  double seconds = 60;                // killed (and reported as a hang) after this
  std::size_t addressSpaceMb = 4096;  // RLIMIT_AS: a runaway allocation fails inside the child
  std::string stdinPath = "/dev/null";
};

struct Outcome {
  std::string command;  // for messages
  int code = -1;        // exit code, or -1 when killed by a signal
  int signal = 0;       // the terminating signal, 0 when it exited
  bool timedOut = false;
  double seconds = 0;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

inline std::string binary() {
  return TOUCHAFFECT_BINARY;
}

// A fresh scratch directory per test, removed at the end unless the test failed (kept to look at).
class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("ta-system-" + std::string(info->test_suite_name()) + "-" +
                                        info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      fs::remove_all(dir_, ec);
    }
  }
  const fs::path& dir() const { return dir_; }
  fs::path operator/(const std::string& name) const { return dir_ / name; }

 private:
  fs::path dir_;
};

// Runs `touchaffect ARGS...` (no shell: every argument is passed as is).
inline Outcome runTouchaffect(const std::vector<std::string>& args, const fs::path& scratch,
                              const Limits& limits = {}) {
  Outcome r;
  r.command = "touchaffect";
  for (const std::string& a : args)
    r.command += " " + a;
  const fs::path outPath = scratch / ".stdout", errPath = scratch / ".stderr";
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
#ifndef TOUCHAFFECT_SANITIZED  // ASan and TSan reserve terabytes of address space for shadow memory
    rlimit as{limits.addressSpaceMb << 20, limits.addressSpaceMb << 20};
    ::setrlimit(RLIMIT_AS, &as);
#endif
    const int in = ::open(limits.stdinPath.c_str(), O_RDONLY);
    const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(in, 0), ::dup2(out, 1), ::dup2(err, 2);
    std::vector<char*> argv;
    const std::string bin = binary();
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > limits.seconds) {
      r.timedOut = true;
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = slurp(outPath);
  r.err = slurp(errPath);
  fs::remove(outPath);
  fs::remove(errPath);
  return r;
}

inline std::string describe(const Outcome& r) {
  std::ostringstream s;
  s << r.command << "\n  exit " << r.code
    << (r.signal ? ", signal " + std::to_string(r.signal) : "") << (r.timedOut ? ", timed out" : "")
    << " after " << r.seconds << " s\n  stderr: " << r.err << "  stdout: " << r.out.substr(0, 400);
  return s.str();
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) result.push_back(line);
  return result;
}

// The failure contract: exit 1 or 2, no signal, no hang; stderr is one error line (plus CLI11's
// help hint for usage errors) containing every string of `mentions`.
inline void expectCleanError(const Outcome& r, const std::vector<std::string>& mentions = {}) {
  SCOPED_TRACE(describe(r));
  EXPECT_FALSE(r.timedOut) << "hangs";
  EXPECT_EQ(r.signal, 0) << "killed by a signal";
  EXPECT_TRUE(r.code == 1 || r.code == 2) << "exit code " << r.code;
  std::vector<std::string> errorLines;
  for (const std::string& line : lines(r.err))
    if (line.find("Run with --help") == std::string::npos) errorLines.push_back(line);
  ASSERT_EQ(errorLines.size(), 1u) << "expected one error line";
  for (const std::string& m : mentions)
    EXPECT_NE(errorLines[0].find(m), std::string::npos) << "the error should mention '" << m << "'";
}

inline void expectSuccess(const Outcome& r) {
  SCOPED_TRACE(describe(r));
  EXPECT_FALSE(r.timedOut);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.code, 0);
}

// What a directory holds: each entry's type and, for regular files, its bytes' hash and size.
// Equal snapshots before and after a run mean nothing was created, removed or changed.
class Snapshot {
 public:
  explicit Snapshot(const fs::path& dir) {
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const auto status = e.symlink_status();
      std::string what = std::to_string(static_cast<int>(status.type()));
      if (fs::is_symlink(status)) what += " -> " + fs::read_symlink(e.path()).string();
      if (fs::is_regular_file(status)) {
        const std::string bytes = slurp(e.path());
        what += " " + std::to_string(bytes.size()) + " " +
                std::to_string(std::hash<std::string>{}(bytes));
      }
      entries_[fs::relative(e.path(), dir).string()] = what;
    }
  }
  bool operator==(const Snapshot&) const = default;
  // The entries that differ, for a readable failure.
  std::string differences(const Snapshot& after) const {
    std::string d;
    for (const auto& [k, v] : entries_)
      if (!after.entries_.count(k))
        d += "  removed " + k + "\n";
      else if (after.entries_.at(k) != v)
        d += "  changed " + k + "\n";
    for (const auto& [k, v] : after.entries_)
      if (!entries_.count(k)) d += "  created " + k + "\n";
    return d;
  }

 private:
  std::map<std::string, std::string> entries_;
};

// Runs the command and checks the whole contract: a clean error, and `dir` exactly as before.
inline Outcome expectRefusedLeavingNothing(const std::vector<std::string>& args,
                                           const fs::path& dir,
                                           const std::vector<std::string>& mentions = {},
                                           const Limits& limits = {}) {
  const Snapshot before(dir);
  Outcome r = runTouchaffect(args, dir, limits);
  expectCleanError(r, mentions);
  const Snapshot after(dir);
  EXPECT_TRUE(before == after) << describe(r) << "the directory changed:\n"
                               << before.differences(after);
  return r;
}

// A small valid corpus, made once per test program by the binary itself (so the formats are the
// ones it writes): a study, its features, a model bundle and a confusion matrix.
struct Corpus {
  fs::path dir, study, features, model;
};

inline const Corpus& corpus() {
  static const Corpus c = [] {
    Corpus k;
    k.dir = fs::temp_directory_path() / ("ta-system-corpus-" + std::to_string(::getpid()));
    fs::remove_all(k.dir);
    fs::create_directories(k.dir);
    k.study = k.dir / "study.h5";
    k.features = k.dir / "features.csv";
    k.model = k.dir / "model.tam";
    auto make = [&](const std::vector<std::string>& args) {
      const Outcome r = runTouchaffect(args, k.dir, Limits{300});
      if (r.code != 0) throw std::runtime_error("corpus: " + describe(r));
    };
    make({"simulate", "--participants", "3", "--seed", "5", "-o", k.study.string()});
    make({"features", k.study.string(), "-o", k.features.string()});
    make({"train", k.study.string(), "--trees", "20", "-o", k.model.string()});
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("ta-system-corpus-" + std::to_string(::getpid())),
                     ec);
    });
    return k;
  }();
  return c;
}

#define TA_REQUIRE_BINARY()                                    \
  do {                                                         \
    if (::ta::system_test::binary().empty() ||                 \
        !std::filesystem::exists(::ta::system_test::binary())) \
      GTEST_SKIP() << "the touchaffect binary is not built";   \
  } while (0)

}  // namespace ta::system_test
