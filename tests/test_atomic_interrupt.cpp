// "Nothing lost": a save or export interrupted part-way leaves the previous file intact.
// Two kinds of interruption: a writer that throws midway (an exception inside the tool), and a
// child process killed with SIGKILL while it writes (power cut, OOM killer, Ctrl-\).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace ta::io {
namespace {

class AtomicInterrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_atomic_interrupt_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Names in the directory other than `keep` (temporaries a writer may have left behind).
  std::vector<std::string> strays(const std::string& keep) const {
    std::vector<std::string> out;
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().filename() != keep) out.push_back(entry.path().filename().string());
    return out;
  }

  fs::path dir_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writePlain(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::string payload(char fill, size_t size) {
  std::string s(size, fill);
  // Distinct header and trailer so a torn file (head of one version, tail of another) shows.
  s.replace(0, 8, std::string("BEGIN-") + fill + fill);
  s.replace(size - 8, 8, std::string("END---") + fill + fill);
  return s;
}

TEST_F(AtomicInterrupt, WriterThrowingMidwayLeavesPreviousFileAndNoTemporary) {
  const std::string target = path("study.h5");
  const std::string previous = payload('a', 4096);
  writePlain(target, previous);

  EXPECT_THROW(writeViaTemporary(target,
                                 [](const std::string& temp) {
                                   std::ofstream out(temp, std::ios::binary);
                                   out << std::string(100000, 'x');  // half a file...
                                   out.flush();
                                   throw std::runtime_error("disk full (simulated)");
                                 }),
               std::runtime_error);
  EXPECT_EQ(slurp(target), previous);
  EXPECT_TRUE(strays("study.h5").empty());
}

TEST_F(AtomicInterrupt, WriterThrowingBeforeCreatingAnythingLeavesPreviousFile) {
  const std::string target = path("forest.taf");
  writePlain(target, "previous");
  EXPECT_THROW(writeViaTemporary(target, [](const std::string&) { throw 42; }), int);
  EXPECT_EQ(slurp(target), "previous");
  EXPECT_TRUE(strays("forest.taf").empty());
}

TEST_F(AtomicInterrupt, FailedRenameLeavesTargetAndRemovesTemporary) {
  // The target is a non-empty directory: rename() must fail, the temp must not be left behind.
  const std::string target = path("report");
  fs::create_directories(target);
  writePlain(target + "/keep.txt", "keep");
  EXPECT_THROW(writeFileAtomically(target, "new bytes"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(slurp(target + "/keep.txt"), "keep");
  EXPECT_TRUE(strays("report").empty());
}

TEST_F(AtomicInterrupt, UnwritableDirectoryThrowsNamingThePath) {
  const std::string target = path("missing_dir/out.csv");
  try {
    writeFileAtomically(target, "x");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(target), std::string::npos) << e.what();
  }
}

TEST_F(AtomicInterrupt, SuccessfulWriteReplacesAndLeavesNoTemporary) {
  const std::string target = path("out.csv");
  writePlain(target, "old");
  writeFileAtomically(target, "new");
  EXPECT_EQ(slurp(target), "new");
  EXPECT_TRUE(strays("out.csv").empty());
}

// A child writes the file slowly through writeViaTemporary; the parent kills it with SIGKILL after
// it has written part of the new content. The target must still hold the previous bytes.
TEST_F(AtomicInterrupt, ChildKilledMidWriteLeavesPreviousFile) {
  const std::string target = path("study.h5");
  const std::string previous = payload('p', 64 * 1024);
  writePlain(target, previous);

  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    try {
      writeViaTemporary(target, [&](const std::string& temp) {
        FILE* f = std::fopen(temp.c_str(), "wb");
        if (!f) ::_exit(3);
        const std::string chunk(64 * 1024, 'n');
        std::fwrite(chunk.data(), 1, chunk.size(), f);
        std::fflush(f);
        const char byte = 1;
        if (::write(ready[1], &byte, 1) != 1) ::_exit(4);
        for (;;) {  // keeps "writing" until killed
          std::fwrite(chunk.data(), 1, chunk.size(), f);
          std::fflush(f);
          ::usleep(1000);
        }
      });
    } catch (...) {
    }
    ::_exit(5);  // not reached: the parent kills us
  }
  ::close(ready[1]);
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1) << "child did not start writing";
  ::close(ready[0]);
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  EXPECT_EQ(slurp(target), previous);
  // SIGKILL gives no chance to clean up: the half-written temporary stays beside the target,
  // under a name that can never be mistaken for it.
  for (const std::string& name : strays("study.h5"))
    EXPECT_EQ(name.rfind("study.h5.tmp.", 0), 0u) << name;
}

// Kill a child at random moments while it rewrites the file over and over with two alternating
// versions: whatever the moment, the file is one complete version, never a torn mixture.
TEST_F(AtomicInterrupt, ChildKilledAtRandomMomentsNeverLeavesTornFile) {
  const std::string target = path("features.csv");
  const std::string previous = payload('o', 200 * 1024);
  const std::string versionA = payload('A', 300 * 1024);
  const std::string versionB = payload('B', 100 * 1024);
  writePlain(target, previous);

  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> delayUs(0, 20000);
  int sawNew = 0;
  for (int round = 0; round < 12; ++round) {
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(ready[0]);
      const char byte = 1;
      // Odd rounds may be killed before the first rename; even rounds only after it, so the
      // test also covers a kill while a version already replaced the previous file.
      const bool signalFirst = round % 2 == 1;
      if (signalFirst && ::write(ready[1], &byte, 1) != 1) ::_exit(4);
      for (unsigned i = 0;; ++i) {
        try {
          writeFileAtomically(target, (i % 2) ? versionB : versionA);
        } catch (...) {
          ::_exit(6);
        }
        if (!signalFirst && i == 0 && ::write(ready[1], &byte, 1) != 1) ::_exit(4);
      }
    }
    ::close(ready[1]);
    char byte = 0;
    ASSERT_EQ(::read(ready[0], &byte, 1), 1);
    ::close(ready[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(delayUs(rng)));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child exited by itself with status " << status;

    const std::string now = slurp(target);
    EXPECT_TRUE(now == previous || now == versionA || now == versionB)
        << "round " << round << ": torn file of " << now.size() << " bytes";
    if (now != previous) ++sawNew;
  }
  EXPECT_GE(sawNew, 6);  // every even round replaced the file before being killed
}

}  // namespace
}  // namespace ta::io
