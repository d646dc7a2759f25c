// `touchaffect import` and `touchaffect info` end to end, through the real executable: the
// example study's import -> info path, exit codes 0/1/2, data on stdout and errors on stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/study_h5.hpp"
#include "tests/command_runner.hpp"

namespace {
namespace fs = std::filesystem;

const std::string kExample = std::string(TOUCHAFFECT_SOURCE_DIR) + "/tests/data/example";

using ta::testing::CommandResult;
using ta::testing::slurp;

class IoCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect executable not built";
    dir_ = fs::temp_directory_path() /
           ("ta_cmd_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  CommandResult run(const std::string& args) { return ta::testing::runTouchaffect(args, dir_); }

  fs::path dir_;
};

TEST_F(IoCommands, ImportThenInfo) {
  const std::string h5 = (dir_ / "example.h5").string();
  const CommandResult imp = run("import '" + kExample + "/manifest.csv' -o '" + h5 + "'");
  ASSERT_EQ(imp.code, 0) << imp.err;
  EXPECT_NE(imp.err.find("8 trials, 2 participants, 4 pressure channels + accelerometer"),
            std::string::npos)
      << imp.err;
  ASSERT_TRUE(fs::exists(h5));
  const ta::Study s = ta::io::loadStudy(h5);
  EXPECT_EQ(s.trials.size(), 8u);
  EXPECT_EQ(s.layout.pressure[0].region, "head");  // layout.csv beside the manifest was used

  const CommandResult info = run("info '" + h5 + "' --json");
  ASSERT_EQ(info.code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["trials"], 8);
  EXPECT_EQ(j["participants"], 2);
  EXPECT_EQ(j["sensors"]["pressure_channels"], 4);
  EXPECT_EQ(j["sensors"]["accelerometer"], true);
  EXPECT_EQ(j["survey"]["rated"], 540);
  EXPECT_EQ(j["trials_per_emotion"].size(), 9u);
  EXPECT_EQ(j["trials_per_emotion"][0]["trials"], 2);  // distressed: e1 and "Distressed"
  EXPECT_NEAR(j["duration_s"]["mean"].get<double>(), 2.5, 1e-9);

  const CommandResult table = run("info '" + kExample + "'");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("Trials per gesture"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("Accelerometer  yes"), std::string::npos) << table.out;
}

TEST_F(IoCommands, BadInputExitsOneWithTheLocation) {
  fs::copy(kExample, dir_ / "study", fs::copy_options::recursive);
  std::ofstream(dir_ / "study" / "manifest.csv", std::ios::app)
      << "X1,P01,furious,PAT,trials/P01-01.csv,1\n";
  const CommandResult r = run("import '" + (dir_ / "study" / "manifest.csv").string() + "' -o '" +
                              (dir_ / "out.h5").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("manifest.csv:10, column 3 (emotion): unknown emotion 'furious'"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(fs::exists(dir_ / "out.h5"));

  std::ofstream(dir_ / "junk.h5") << "not hdf5";
  const CommandResult info = run("info '" + (dir_ / "junk.h5").string() + "'");
  EXPECT_EQ(info.code, 1);
  EXPECT_NE(info.err.find("not an HDF5 file"), std::string::npos) << info.err;
}

TEST_F(IoCommands, UsageErrorsExitTwo) {
  EXPECT_EQ(run("import '" + kExample + "/manifest.csv'").code, 2);  // no -o
  EXPECT_EQ(run("info a b").code, 2);
  const CommandResult help = run("import --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--survey"), std::string::npos);
}

}  // namespace
