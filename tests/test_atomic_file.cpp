// Atomic writes: a write that fails midway leaves the previous file byte-identical and no
// temporary files behind — for plain files and for HDF5 study files (saveStudy). The
// SIGKILL-while-writing case is in test_atomic_interrupt.cpp.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/study_h5.hpp"

namespace ta::io {
namespace {
namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_atomic_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int entries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      (void)e;
      ++n;
    }
    return n;
  }
  fs::path dir_;
};

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

Study smallStudy(int trials, int samples) {
  Study s;
  s.name = "atomic";
  for (int c = 0; c < 8; ++c)
    s.layout.pressure.push_back({"c" + std::to_string(c), "back", {}});
  s.layout.hasAccelerometer = true;
  s.emotions = affectGridEmotions();
  s.gestures = paperGestures();
  s.participants = {"P01"};
  for (int i = 0; i < trials; ++i) {
    Trial t;
    t.id = "t" + std::to_string(i);
    t.participant = 0;
    t.emotion = i % 9;
    t.gesture = i % 26;
    t.sampleRate = 50;
    t.pressure = SignalMatrix::Constant(samples, 8, float(i));
    t.accel = SignalMatrix::Constant(samples, 3, 0.5f);
    s.trials.push_back(t);
  }
  return s;
}

TEST_F(AtomicFile, CreatesAndReplaces) {
  const std::string p = path("out.txt");
  writeFileAtomically(p, "first");
  EXPECT_EQ(slurp(p), "first");
  writeFileAtomically(p, std::string("second\0binary", 13));
  EXPECT_EQ(slurp(p), std::string("second\0binary", 13));
  EXPECT_EQ(readFile(p), std::string("second\0binary", 13));
  writeFileAtomically(p, "");
  EXPECT_EQ(fs::file_size(p), 0u);
  EXPECT_EQ(entries(), 1);
}

TEST_F(AtomicFile, WriterThrowingMidwayLeavesPreviousFileByteIdentical) {
  const std::string p = path("study.h5");
  std::string previous(100000, '\0');
  for (size_t i = 0; i < previous.size(); ++i)
    previous[i] = char(i * 31 % 251);
  writeFileAtomically(p, previous);
  EXPECT_THROW(writeViaTemporary(p,
                                 [](const std::string& temp) {
                                   std::ofstream out(temp, std::ios::binary);
                                   out << std::string(50000, 'x');
                                   out.flush();
                                   throw std::runtime_error("disk on fire");
                                 }),
               std::runtime_error);
  EXPECT_EQ(slurp(p), previous);
  EXPECT_EQ(entries(), 1) << "a temporary file was left behind";
}

TEST_F(AtomicFile, FailedCreateInMissingDirectoryLeavesNothing) {
  const std::string p = path("no/such/dir/out.txt");
  try {
    writeFileAtomically(p, "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  EXPECT_THROW(saveStudy(smallStudy(2, 10), p), std::runtime_error);
  EXPECT_EQ(entries(), 0);
}

TEST_F(AtomicFile, ReadFileNamesTheMissingPath) {
  try {
    readFile(path("missing.csv"));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos);
  }
}

// A study save that runs out of room halfway (RLIMIT_FSIZE in a child process makes every write
// past 64 KiB fail with EFBIG): the save reports an error, the previous study file is untouched.
TEST_F(AtomicFile, SaveStudyFailingMidwayKeepsPreviousStudy) {
  const std::string p = path("study.h5");
  saveStudy(smallStudy(3, 20), p);
  const std::string previous = slurp(p);
  const Study big = smallStudy(40, 2000);  // ~3.5 MB of samples
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{64 * 1024, 64 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    int code = 3;
    try {
      saveStudy(big, p);
      code = 0;  // must not succeed
    } catch (const std::runtime_error&) {
      code = 1;  // the expected error
    } catch (...) {
      code = 2;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_EQ(slurp(p), previous);
  EXPECT_EQ(entries(), 1) << "a temporary file was left behind";
  EXPECT_EQ(loadStudy(p).trials.size(), 3u);
}

}  // namespace
}  // namespace ta::io
