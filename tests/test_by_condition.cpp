// Accuracy by condition column (docs/report.md#conditions): every column the trials carry, free
// values, counted from the analysis' out-of-fold decisions; in the report's text, JSON and CSV
// only when the study has conditions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "command_runner.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/simulator/simulator.hpp"
#include "io/report_csv.hpp"
#include "io/report_json.hpp"
#include "io/study_h5.hpp"

namespace fs = std::filesystem;
using namespace ta;

namespace {

// The simulated study with two lab-made columns: the robot's motion on every trial, a lab visit
// on some (the others count under "-").
Study studyWithConditions() {
  SimulatorOptions so;
  so.participants = 4;
  Study s = simulateStudy(so);
  for (size_t i = 0; i < s.trials.size(); ++i) {
    s.trials[i].conditions["robot_motion"] = i % 3 == 0 ? "breathing" : "still";
    if (i % 2 == 0) s.trials[i].conditions["visit"] = "morning";
  }
  return s;
}

AnalysisOptions quick() {
  AnalysisOptions o;
  o.forest.trees = 10;
  o.folds = 2;
  o.explain.importance = false;
  o.explain.lopo = false;
  return o;
}

}  // namespace

TEST(ByCondition, AccuracyPerValueOfEveryColumn) {
  const Study s = studyWithConditions();
  const Analysis a = analyzeStudy(s, quick());
  ASSERT_EQ(a.byCondition.size(), 2u);
  EXPECT_EQ(a.byCondition[0].column, "robot_motion");
  EXPECT_EQ(a.byCondition[1].column, "visit");
  ASSERT_EQ(a.byCondition[1].values.size(), 2u);
  EXPECT_EQ(a.byCondition[1].values[0].value, "-");
  EXPECT_EQ(a.byCondition[1].values[1].value, "morning");
  // Recounted by hand from the pooled decisions.
  const CvResult& pooled = *a.affectPooled;
  for (const ConditionValueResult& v : a.byCondition[0].values) {
    int n = 0, correct = 0;
    for (size_t k = 0; k < a.sampleTrial.size(); ++k)
      if (s.trials[size_t(a.sampleTrial[k])].conditions.at("robot_motion") == v.value) {
        ++n;
        correct += pooled.decided[k] == pooled.truth[k];
      }
    EXPECT_EQ(v.samples, n);
    EXPECT_DOUBLE_EQ(v.affectPooled, double(correct) / n);
    EXPECT_TRUE(std::isfinite(v.affectIndividual));
    EXPECT_TRUE(std::isfinite(v.gesturePooled));
  }
  int total = 0;
  for (const ConditionValueResult& v : a.byCondition[0].values)
    total += v.samples;
  EXPECT_EQ(size_t(total), a.sampleTrial.size());
}

TEST(ByCondition, ReportOutputsOnlyWhenTheStudyHasConditions) {
  AnalysisOptions o = quick();
  o.individual = false;
  const Analysis with = analyzeStudy(studyWithConditions(), o);
  const auto j = io::analysisJson(with);
  ASSERT_TRUE(j.contains("by_condition"));
  EXPECT_EQ(j["by_condition"][0]["column"], "robot_motion");
  EXPECT_TRUE(j["by_condition"][0]["values"][0]["affect_individual"].is_null());  // not run
  bool csv = false;
  for (const auto& [name, body] : io::reportCsvTables(with))
    if (name == "by_condition.csv") {
      csv = true;
      EXPECT_EQ(body.rfind("column,value,samples,affect_pooled,affect_individual,gesture_pooled\n"
                           "robot_motion,breathing,",
                           0),
                0u)
          << body;
    }
  EXPECT_TRUE(csv);

  SimulatorOptions so;
  so.participants = 4;
  const Analysis without = analyzeStudy(simulateStudy(so), o);
  EXPECT_TRUE(without.byCondition.empty());
  EXPECT_FALSE(io::analysisJson(without).contains("by_condition"));
  for (const auto& [name, body] : io::reportCsvTables(without))
    EXPECT_NE(name, "by_condition.csv");
}

TEST(ByCondition, TextReportOfAStudyFile) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "the touchaffect binary is not built";
  const fs::path dir = fs::temp_directory_path() / ("ta-conditions-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::saveStudy(studyWithConditions(), (dir / "s.h5").string());
  const auto r = ta::testing::runTouchaffect(
      "report '" + (dir / "s.h5").string() +
          "' --trees 10 --folds 2 --no-individual --no-lopo --no-importance --quiet",
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const size_t at = r.out.find("Accuracy by condition\n=====");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot_motion", at), std::string::npos);
  EXPECT_NE(r.out.find("breathing", at), std::string::npos);
  EXPECT_NE(r.out.find("morning", at), std::string::npos);
  fs::remove_all(dir);
}
