// The `evaluate` and `report` commands end to end through the real binary: output, JSON schema,
// CSV export, and errors with exit codes (1 bad input naming file:line:column, 2 usage).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/atomic_file.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

// One directory per test and process: ctest runs this file's tests in parallel, and a shared
// stderr file let one test read another's (an empty or foreign error message).
fs::path scratch() {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() /
                       ("ta_test_evaluate_cli_" + std::string(test ? test->name() : "none") + "_" +
                        std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

CliRun run(const std::string& args) {
  const std::string binary = TOUCHAFFECT_BINARY;
  const fs::path errPath = scratch() / "stderr.txt";
  const std::string cmd = "'" + binary + "' " + args + " 2>'" + errPath.string() + "'";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
    r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errPath);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = (scratch() / name).string();
  ta::io::writeFileAtomically(p, text);
  return p;
}

// Rows: e1 all right (10); e2 6 right, 4 decided e1; e5 no samples; the rest 5 right each.
std::string confusionCsv() {
  std::string s = ",e1,e2,e3,e4,e5,e6,e7,e8,e9\n";
  for (int i = 0; i < 9; ++i) {
    s += "e" + std::to_string(i + 1);
    for (int j = 0; j < 9; ++j) {
      int v = 0;
      if (i == 0 && j == 0) v = 10;
      if (i == 1) v = j == 1 ? 6 : (j == 0 ? 4 : 0);
      if (i > 1 && i != 4 && i == j) v = 5;
      s += "," + std::to_string(v);
    }
    s += "\n";
  }
  return s;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(TOUCHAFFECT_BINARY).empty() || !fs::exists(TOUCHAFFECT_BINARY))
      GTEST_SKIP() << "touchaffect binary not built";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};

TEST_F(Cli, EvaluateJsonSchemaAndValues) {
  const std::string conf = write("conf.csv", confusionCsv());
  const CliRun r = run("evaluate --confusion '" + conf + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["schema"], "touchaffect.evaluate");
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_DOUBLE_EQ(j["samples"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(j["accuracy"].get<double>(), 46.0 / 50.0);
  for (const char* key : {"LD", "LE", "LE2", "LC", "LV", "LA"}) {
    ASSERT_TRUE(j["losses"].contains(key)) << key;
    const auto& t = j["losses"][key];
    ASSERT_EQ(t["per_emotion"].size(), 9u);
    for (const char* col : {"classifier", "class_frequency", "chance", "worst_case"}) {
      EXPECT_TRUE(t["average"].contains(col)) << key << " " << col;
      EXPECT_TRUE(t["per_emotion"][0].contains(col)) << key << " " << col;
    }
  }
  const auto& ld = j["losses"]["LD"];
  EXPECT_DOUBLE_EQ(ld["per_emotion"][1]["classifier"].get<double>(), 0.4);
  // e5 has no samples: reported as such, not divided by zero.
  EXPECT_FALSE(ld["per_emotion"][4]["has_samples"].get<bool>());
  EXPECT_TRUE(ld["per_emotion"][4]["classifier"].is_null());
  EXPECT_EQ(ld["average"]["emotions_with_samples"], 8);
  EXPECT_NEAR(ld["average"]["classifier"].get<double>(), 0.4 / 8, 1e-12);
  // Class frequency for e2 under L_D: 1 - N_2/N = 1 - 10/50.
  EXPECT_NEAR(ld["per_emotion"][1]["class_frequency"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(ld["per_emotion"][1]["chance"].get<double>(), 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(j["losses"]["LE"]["per_emotion"][1]["classifier"].get<double>(),
              0.4 / (2 * std::sqrt(2.0)), 1e-12);
  // e2 -> e1 is the same arousal row: free under L_A, so a 100% decrease vs L_D.
  EXPECT_NEAR(j["near_miss"]["LA"][1]["classifier_decrease_percent"].get<double>(), 100.0, 1e-9);
}

TEST_F(Cli, EvaluateTextAndUserLoss) {
  const std::string conf = write("conf.csv", confusionCsv());
  std::string loss;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j)
      loss += (j ? "," : "") + std::to_string(i == j ? 0 : (i < 3 ? 4 : 1));
    loss += "\n";
  }
  const std::string lossPath = write("loss.csv", loss);
  const CliRun text = run("evaluate --confusion '" + conf + "' --loss-matrix '" + lossPath +
                          "' --loss-key therapy");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("overall accuracy 92.0%"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("LE2 (squared Euclidean)"), std::string::npos);
  EXPECT_NE(text.out.find("therapy (user loss"), std::string::npos);
  EXPECT_NE(text.out.find("e5: no samples"), std::string::npos);
  const CliRun js = run("evaluate --confusion '" + conf + "' --loss-matrix '" + lossPath +
                        "' --loss-key therapy --json");
  ASSERT_EQ(js.code, 0) << js.err;
  const auto j = nlohmann::json::parse(js.out);
  // e2 decided e1 4 times out of 10 at a normalised cost of 1.
  EXPECT_NEAR(j["losses"]["therapy"]["per_emotion"][1]["classifier"].get<double>(), 0.4, 1e-12);
  EXPECT_FALSE(j["loss_matrices"]["therapy"]["symmetric"].get<bool>());
}

TEST_F(Cli, EvaluateErrors) {
  std::string bad = confusionCsv();
  bad.replace(bad.find("\ne3,") + 4, 1, "-3");  // line 4, column 4
  const CliRun r = run("evaluate --confusion '" + write("bad.csv", bad) + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.csv:4:4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("non-negative"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  const CliRun missing = run("evaluate --confusion '" + (scratch() / "nope.csv").string() + "'");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos);

  EXPECT_EQ(run("evaluate").code, 2);  // --confusion is required
  const std::string conf = write("conf.csv", confusionCsv());
  const CliRun builtin =
      run("evaluate --confusion '" + conf + "' --loss-matrix '" + conf + "' --loss-key LE");
  EXPECT_EQ(builtin.code, 1);
  EXPECT_NE(builtin.err.find("built-in"), std::string::npos);
}

TEST_F(Cli, ReportOnSmallStudyJsonAndCsv) {
  // A small, fast analysis: few trees, 2 folds, no per-participant CV.
  const std::string common = "report --trees 6 --folds 2 --no-individual --quiet --threads 2";
  const CliRun js = run(common + " --json");
  ASSERT_EQ(js.code, 0) << js.err;
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["schema"], "touchaffect.report");
  ASSERT_FALSE(j["affect"]["pooled"].is_null());
  EXPECT_TRUE(j["affect"]["individual"].is_null());
  ASSERT_FALSE(j["grid"].is_null()) << j["grid_absent_reason"];
  for (const char* key : {"LD", "LE", "LE2", "LC", "LV", "LA"})
    EXPECT_TRUE(j["grid"]["losses"]["pooled"].contains(key)) << key;
  ASSERT_FALSE(j["fusion"].is_null()) << j["fusion_absent_reason"];
  EXPECT_EQ(j["fusion"]["sweep"].size(), 11u);
  EXPECT_DOUBLE_EQ(j["fusion"]["direct_accuracy"].get<double>(),
                   j["affect"]["pooled"]["accuracy"].get<double>());

  const fs::path dir = scratch() / "csv";
  fs::remove_all(dir);
  const CliRun csv = run(common + " --csv '" + dir.string() + "'");
  ASSERT_EQ(csv.code, 0) << csv.err;
  for (const char* f : {"affect_accuracy.csv", "affect_confusion_pooled.csv", "loss_LD.csv",
                        "loss_LA.csv", "near_miss_pooled.csv", "decisions.csv",
                        "gesture_confusion.csv", "gesture_top_confusions.csv", "fusion_sweep.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "loss_LD.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "emotion,samples_flag,classifier_pooled,classifier_individual,class_frequency,chance,"
            "worst_case");
  // Leftover temporaries would mean a non-atomic write.
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().extension(), ".csv") << entry.path();

  EXPECT_EQ(run(common + " --json --csv '" + dir.string() + "'").code, 2);
  EXPECT_EQ(run(common + " --subset e1,nope").code, 1);
}

}  // namespace
