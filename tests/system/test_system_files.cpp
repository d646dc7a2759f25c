// Nothing the user had is lost: outputs onto devices, FIFOs and symlinks, outputs onto an input,
// a full filesystem, a killed writer's temporaries, endless or huge inputs, and the same seed
// giving the same bytes. Every case runs the real binary.
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "tests/system/harness.hpp"

namespace ta::system_test {
namespace {

bool isCharacterDevice(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

bool isFifo(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

// The pid of a process that has exited (and been reaped): no process runs under it now.
pid_t deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

std::vector<std::string> args(std::initializer_list<std::string> a) {
  return a;
}

// Reads everything written to a FIFO, on a thread, until `finish` (called once the writer has
// exited) returns it. Opened before the writer comes, without blocking, so a writer that does not
// wait for a reader finds one, and a writer that never comes cannot hang the test.
class FifoReader {
 public:
  explicit FifoReader(const fs::path& fifo)
      : fd_(::open(fifo.c_str(), O_RDONLY | O_NONBLOCK)), thread_([this] { drain(); }) {}
  std::string finish() {
    stop_ = true;
    thread_.join();
    return bytes_;
  }
  ~FifoReader() {
    if (thread_.joinable()) finish();
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  void drain() {
    char buf[1 << 16];
    while (fd_ >= 0) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n > 0) {
        bytes_.append(buf, size_t(n));
        continue;
      }
      if (stop_) break;  // the writer has exited and everything it wrote is read
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  int fd_;
  std::atomic<bool> stop_{false};
  std::string bytes_;
  std::thread thread_;
};

// A small tmpfs mounted on `dir` for the test's lifetime (needs root); `mounted()` false otherwise.
class SmallFilesystem {
 public:
  SmallFilesystem(const fs::path& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir_);
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~SmallFilesystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

// Fills the filesystem holding `dir` to within `leaveBytes` of full.
void fill(const fs::path& dir, size_t leaveBytes) {
  const std::string chunk(4096, 'x');
  std::ofstream out(dir / "filler", std::ios::binary);
  const auto space = fs::space(dir);
  for (size_t left = space.available; left > leaveBytes + chunk.size(); left -= chunk.size())
    out.write(chunk.data(), std::streamsize(chunk.size()));
}

// A study as CSV recordings (manifest, two trials, a survey), for `import`.
fs::path writeCsvStudy(const fs::path& dir) {
  fs::create_directories(dir);
  spit(dir / "manifest.csv",
       "trial_id,participant,emotion,gesture,file\n"
       "t1,P01,relaxed,STROKE,t1.csv\n"
       "t2,P02,e1,pat,t2.csv\n");
  for (const char* name : {"t1.csv", "t2.csv"}) {
    std::string s = "time,a,b,acc_x,acc_y,acc_z\n";
    for (int i = 0; i < 50; ++i)
      s += std::to_string(i * 0.02) + "," + std::to_string(i % 7) + "," + std::to_string(i % 5) +
           ",0,0,1\n";
    spit(dir / name, s);
  }
  return dir / "manifest.csv";
}

// --- Outputs onto devices, FIFOs and symlinks -------------------------------------------------

TEST(SystemFiles, OutputOntoDevNullWritesThroughAndKeepsTheDevice) {
  TA_REQUIRE_BINARY();
  ASSERT_TRUE(isCharacterDevice("/dev/null"));
  const Corpus& c = corpus();
  Scratch s;
  expectSuccess(runTouchaffect({"features", c.study.string(), "-o", "/dev/null"}, s.dir()));
  EXPECT_TRUE(isCharacterDevice("/dev/null")) << "/dev/null was replaced";
  expectSuccess(runTouchaffect(
      {"simulate", "--participants", "1", "-q", "--seed", "3", "-o", "/dev/null"}, s.dir()));
  EXPECT_TRUE(isCharacterDevice("/dev/null")) << "/dev/null was replaced";
  for (const auto& e : fs::directory_iterator("/dev"))
    EXPECT_EQ(e.path().filename().string().find("null.tmp."), std::string::npos) << e.path();
}

TEST(SystemFiles, OutputOntoDevFullReportsTheFullDisk) {
  TA_REQUIRE_BINARY();
  if (!isCharacterDevice("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const Corpus& c = corpus();
  Scratch s;
  expectCleanError(runTouchaffect({"features", c.study.string(), "-o", "/dev/full"}, s.dir()),
                   {"/dev/full", "No space left"});
  expectCleanError(
      runTouchaffect({"train", c.study.string(), "--trees", "5", "-o", "/dev/full"}, s.dir()),
      {"/dev/full", "No space left"});
  expectCleanError(
      runTouchaffect({"simulate", "--participants", "1", "-q", "-o", "/dev/full"}, s.dir()),
      {"/dev/full", "No space left"});
  EXPECT_TRUE(isCharacterDevice("/dev/full"));
  EXPECT_TRUE(isCharacterDevice("/dev/null"));
}

TEST(SystemFiles, OutputOntoAFifoNobodyReadsIsRefusedAndKept) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  ASSERT_EQ(::mkfifo((s / "pipe").c_str(), 0644), 0);
  const Outcome r =
      expectRefusedLeavingNothing({"features", c.study.string(), "-o", (s / "pipe").string()},
                                  s.dir(), {"pipe", "FIFO"}, Limits{30});
  EXPECT_LT(r.seconds, 20) << "waited for a reader";
  EXPECT_TRUE(isFifo(s / "pipe"));
}

TEST(SystemFiles, OutputOntoAFifoWithAReaderWritesThrough) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  ASSERT_EQ(::mkfifo((s / "pipe").c_str(), 0644), 0);
  {
    FifoReader reader(s / "pipe");
    expectSuccess(
        runTouchaffect({"features", c.study.string(), "-o", (s / "pipe").string()}, s.dir()));
    EXPECT_EQ(reader.finish(), slurp(c.features));
  }
  EXPECT_TRUE(isFifo(s / "pipe")) << "the FIFO was replaced";
  {  // a study file (HDF5 writes a named file) comes through the FIFO whole
    FifoReader reader(s / "pipe");
    expectSuccess(runTouchaffect(
        {"simulate", "--participants", "1", "-q", "--seed", "4", "-o", (s / "pipe").string()},
        s.dir()));
    const std::string streamed = reader.finish();
    expectSuccess(runTouchaffect(
        {"simulate", "--participants", "1", "-q", "--seed", "4", "-o", (s / "s.h5").string()},
        s.dir()));
    EXPECT_EQ(streamed, slurp(s / "s.h5"));
  }
  EXPECT_TRUE(isFifo(s / "pipe"));
}

TEST(SystemFiles, OutputOntoASymlinkReplacesItsTargetAndKeepsTheLink) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  fs::create_directories(s / "real");
  spit(s / "real" / "features.csv", "old");
  fs::create_symlink("real/features.csv", s / "link.csv");
  expectSuccess(
      runTouchaffect({"features", c.study.string(), "-o", (s / "link.csv").string()}, s.dir()));
  EXPECT_TRUE(fs::is_symlink(s / "link.csv")) << "the symlink was replaced";
  EXPECT_EQ(fs::read_symlink(s / "link.csv"), "real/features.csv");
  EXPECT_EQ(slurp(s / "real" / "features.csv"), slurp(c.features));
  // A dangling link: the file it names is created; the link stays.
  fs::create_symlink("real/model.tam", s / "model-link.tam");
  expectSuccess(runTouchaffect(
      {"train", c.study.string(), "--trees", "5", "-o", (s / "model-link.tam").string()}, s.dir()));
  EXPECT_TRUE(fs::is_symlink(s / "model-link.tam"));
  EXPECT_TRUE(fs::is_regular_file(s / "real" / "model.tam"));
  // No temporary left anywhere.
  for (const auto& e : fs::recursive_directory_iterator(s.dir()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

// --- Outputs onto an input --------------------------------------------------------------------

TEST(SystemFiles, OutputOntoTheInputStudyIsRefused) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  fs::copy_file(c.study, s / "S.h5");
  const std::string study = (s / "S.h5").string();
  expectRefusedLeavingNothing({"features", study, "-o", study}, s.dir(), {"S.h5", "input"});
  expectRefusedLeavingNothing({"train", study, "-o", study}, s.dir(), {"S.h5", "input"});
  expectRefusedLeavingNothing({"early", study, "--json", study}, s.dir(), {"S.h5", "input"});
  // The same file however it is reached: another spelling, a symlink, a hard link.
  fs::create_directories(s / "sub");
  expectRefusedLeavingNothing({"features", study, "-o", (s / "sub" / ".." / "S.h5").string()},
                              s.dir(), {"input"});
  fs::create_symlink("S.h5", s / "alias.h5");
  expectRefusedLeavingNothing({"train", study, "-o", (s / "alias.h5").string()}, s.dir(),
                              {"input"});
  fs::create_hard_link(s / "S.h5", s / "hard.h5");
  expectRefusedLeavingNothing({"features", study, "-o", (s / "hard.h5").string()}, s.dir(),
                              {"input"});
  expectRefusedLeavingNothing({"train", (s / "alias.h5").string(), "-o", study}, s.dir(),
                              {"input"});
}

TEST(SystemFiles, ImportOntoItsManifestSurveyOrRecordingIsRefused) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path manifest = writeCsvStudy(s / "study");
  spit(s / "study" / "survey.csv", "participant,emotion,gesture,rating\n");
  for (const char* victim : {"manifest.csv", "survey.csv", "t2.csv"})
    expectRefusedLeavingNothing(
        {"import", manifest.string(), "-o", (s / "study" / victim).string()}, s.dir(),
        {victim, "input"});
  spit(s / "layout.csv", "channel,region,x,y\n");
  expectRefusedLeavingNothing({"import", manifest.string(), "--layout", (s / "layout.csv").string(),
                               "-o", (s / "layout.csv").string()},
                              s.dir(), {"layout.csv", "input"});
  // A folder as the study: its files are inputs too.
  expectRefusedLeavingNothing(
      {"features", (s / "study").string(), "-o", (s / "study" / "t1.csv").string()}, s.dir(),
      {"t1.csv", "input"});
  expectRefusedLeavingNothing({"import-haart", (s / "study").string(), "-o", manifest.string()},
                              s.dir(), {"manifest.csv", "input"});
}

TEST(SystemFiles, OtherOutputsOntoTheirInputsAreRefused) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  fs::copy_file(c.model, s / "model.tam");
  expectRefusedLeavingNothing({"live", "--model", (s / "model.tam").string(), "--listen", "stdio",
                               "--stats-json", (s / "model.tam").string()},
                              s.dir(), {"model.tam", "input"});
  // report --csv DIR would write DIR/decisions.csv: not when that is the --loss-matrix.
  fs::create_directories(s / "tables");
  std::string loss = "";
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j)
      loss += std::string(j ? "," : "") + (i == j ? "0" : "1");
    loss += "\n";
  }
  spit(s / "tables" / "decisions.csv", loss);
  expectRefusedLeavingNothing(
      {"report", c.study.string(), "--trees", "5", "--folds", "2", "--no-individual", "--quiet",
       "--loss-matrix", "mine=" + (s / "tables" / "decisions.csv").string(), "--csv",
       (s / "tables").string()},
      s.dir(), {"decisions.csv", "input"}, Limits{120});
  // screenshot --out DIR writes DIR/VIEW.png: not over the study.
  fs::create_directories(s / "shots");
  fs::copy_file(c.study, s / "shots" / "dashboard.png");
  expectRefusedLeavingNothing(
      {"screenshot", (s / "shots" / "dashboard.png").string(), "--out", (s / "shots").string()},
      s.dir(), {"dashboard.png", "input"});
}

// --- A full filesystem and killed writers -----------------------------------------------------

TEST(SystemFiles, FullFilesystemGivesOneErrorNoCrashNoPartialFile) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const fs::path manifest = writeCsvStudy(s / "study");
  SmallFilesystem small(s / "full", "200k");
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  fill(s / "full", 8 << 10);
  const Snapshot before(s / "full");
  // The study file (HDF5) and a features table, onto a nearly full filesystem.
  expectCleanError(
      runTouchaffect({"import", manifest.string(), "-o", (s / "full" / "x.h5").string()}, s.dir()),
      {"x.h5", "No space left"});
  expectCleanError(
      runTouchaffect(
          {"simulate", "--participants", "1", "-q", "-o", (s / "full" / "y.h5").string()}, s.dir()),
      {"y.h5"});
  expectCleanError(
      runTouchaffect({"features", c.study.string(), "-o", (s / "full" / "f.csv").string()},
                     s.dir()),
      {"f.csv", "No space left"});
  // report --csv: every table or none.
  expectCleanError(
      runTouchaffect({"report", c.study.string(), "--trees", "5", "--folds", "2", "--no-individual",
                      "--quiet", "--csv", (s / "full" / "tables").string()},
                     s.dir(), Limits{120}),
      {"No space left"});
  const Snapshot after(s / "full");
  EXPECT_TRUE(before == after) << "left behind:\n" << before.differences(after);
}

TEST(SystemFiles, ReportCsvWritesEveryTable) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const Outcome r = runTouchaffect({"report", c.study.string(), "--trees", "5", "--folds", "2",
                                    "--quiet", "--csv", (s / "tables").string()},
                                   s.dir(), Limits{120});
  expectSuccess(r);
  const auto listed = lines(r.out);
  EXPECT_GE(listed.size(), 10u);
  for (const std::string& p : listed)
    EXPECT_TRUE(fs::is_regular_file(p)) << p;
  int files = 0;
  for (const auto& e : fs::directory_iterator(s / "tables"))
    files += e.is_regular_file();
  EXPECT_EQ(size_t(files), listed.size()) << "a temporary was left";
}

TEST(SystemFiles, AKilledWritersTemporaryIsRemovedByTheNextWrite) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const std::string out = (s / "f.csv").string();
  const std::string stale = out + ".tmp." + std::to_string(deadPid()) + ".0";
  const std::string live = out + ".tmp." + std::to_string(::getpid()) + ".0";  // still running
  const std::string foreign = out + ".tmp.notapid";
  for (const std::string& p : {stale, live, foreign})
    spit(p, "partial");
  expectSuccess(runTouchaffect({"features", c.study.string(), "-o", out}, s.dir()));
  EXPECT_FALSE(fs::exists(stale)) << "the dead writer's temporary is still there";
  EXPECT_TRUE(fs::exists(live)) << "a running writer's temporary was removed";
  EXPECT_TRUE(fs::exists(foreign));
  // The same for a study file (HDF5 through a temporary).
  const std::string study = (s / "s.h5").string();
  const std::string staleStudy = study + ".tmp." + std::to_string(deadPid()) + ".3";
  spit(staleStudy, "partial");
  expectSuccess(runTouchaffect({"simulate", "--participants", "1", "-q", "-o", study}, s.dir()));
  EXPECT_FALSE(fs::exists(staleStudy));
}

// --- Endless, huge and non-regular inputs -----------------------------------------------------

TEST(SystemFiles, EndlessInputsAreRefusedWithoutGrowingMemory) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const fs::path manifest = writeCsvStudy(s / "study");
  const Limits bounded{30, 1024};  // a read of /dev/zero would hit the 1 GB address-space limit
  const std::string zero = "/dev/zero";
  const std::vector<std::vector<std::string>> cases = {
      {"evaluate", "--confusion", zero},
      {"report", c.study.string(), "--trees", "5", "--loss-matrix", zero},
      {"import", zero, "-o", (s / "x.h5").string()},
      {"import", manifest.string(), "--survey", zero, "-o", (s / "x.h5").string()},
      {"import", manifest.string(), "--layout", zero, "-o", (s / "x.h5").string()},
      {"live", "--model", zero, "--listen", "stdio"},
      {"features", zero, "-o", (s / "f.csv").string()},
      {"info", zero},
  };
  for (const auto& a : cases) {
    const Outcome r =
        expectRefusedLeavingNothing(a, s.dir(), {zero, "not a regular file"}, bounded);
    EXPECT_LT(r.seconds, 20);
  }
  // A FIFO nobody writes to: refused at once, not waited on.
  ASSERT_EQ(::mkfifo((s / "pipe.csv").c_str(), 0644), 0);
  for (const auto& a : std::vector<std::vector<std::string>>{
           {"evaluate", "--confusion", (s / "pipe.csv").string()},
           {"import", (s / "pipe.csv").string(), "-o", (s / "x.h5").string()},
           {"live", "--model", (s / "pipe.csv").string(), "--listen", "stdio"},
           {"info", (s / "pipe.csv").string()}})
    expectRefusedLeavingNothing(a, s.dir(), {"pipe.csv", "FIFO"}, bounded);
}

TEST(SystemFiles, HugeInputsAreRefusedBySize) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path manifest = writeCsvStudy(s / "study");
  // Sparse files: large sizes, no disk used (and not snapshotted: the snapshot reads them).
  const fs::path big = s / "big";
  fs::create_directories(big);
  const auto sparse = [&](const std::string& name, uintmax_t bytes) {
    spit(big / name, "");
    fs::resize_file(big / name, bytes);
    return (big / name).string();
  };
  const std::string bigModel = sparse("big.tam", uintmax_t(3) << 30);
  const std::string bigMatrix = sparse("big.csv", uintmax_t(200) << 20);
  const Limits bounded{30, 1024};
  expectCleanError(
      runTouchaffect({"live", "--model", bigModel, "--listen", "stdio"}, s.dir(), bounded),
      {"big.tam", "larger than"});
  expectCleanError(runTouchaffect({"evaluate", "--confusion", bigMatrix}, s.dir(), bounded),
                   {"big.csv", "larger than"});
  expectCleanError(runTouchaffect({"import", manifest.string(), "--survey", bigMatrix, "-o",
                                   (s / "x.h5").string()},
                                  s.dir(), bounded),
                   {"big.csv", "larger than"});
  EXPECT_FALSE(fs::exists(s / "x.h5"));
  EXPECT_EQ(fs::file_size(big / "big.tam"), uintmax_t(3) << 30);
  fs::remove_all(big);
}

// --- The same input gives the same bytes ------------------------------------------------------

TEST(SystemFiles, SameSeedAndSameManifestGiveIdenticalStudyFiles) {
  TA_REQUIRE_BINARY();
  Scratch s;
  for (const char* name : {"a.h5", "b.h5"}) {
    expectSuccess(runTouchaffect(
        {"simulate", "--seed", "7", "--participants", "2", "-q", "-o", (s / name).string()},
        s.dir()));
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // a time stamp would differ
  }
  EXPECT_TRUE(slurp(s / "a.h5") == slurp(s / "b.h5")) << "simulate --seed 7 differs between runs";
  const fs::path manifest = writeCsvStudy(s / "study");
  for (const char* name : {"m1.h5", "m2.h5"}) {
    expectSuccess(
        runTouchaffect({"import", manifest.string(), "-o", (s / name).string()}, s.dir()));
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  }
  EXPECT_TRUE(slurp(s / "m1.h5") == slurp(s / "m2.h5")) << "two imports of a manifest differ";
  // As a user checks it.
  const pid_t cmp = ::fork();
  if (cmp == 0) {
    ::execlp("cmp", "cmp", "-s", (s / "a.h5").c_str(), (s / "b.h5").c_str(), nullptr);
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(cmp, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) != 127) EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace ta::system_test
