// Trimming and annotating a recorded trial (docs/formats.md#trims): reversible in memory and on
// disk (the study file keeps every recorded frame), used by the features, carried through the
// recording journal (so a trim survives a killed recorder), refused with a clear error when the
// range does not fit; and the `trim` / `annotate` commands on a real file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "command_runner.hpp"
#include "core/error.hpp"
#include "core/features/features.hpp"
#include "core/simulator/simulator.hpp"
#include "core/study_edit.hpp"
#include "io/study_edit_file.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"

namespace fs = std::filesystem;
using namespace ta;
using io::loadStudy;
using io::saveStudy;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ta-trim-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Study smallStudy() {
  SimulatorOptions o;
  o.participants = 2;
  Study s = simulateStudy(o);
  s.trials.resize(12);
  return s;
}

bool sameSignals(const Trial& a, const Trial& b) {
  return a.pressure == b.pressure && a.accel == b.accel;
}

}  // namespace

TEST(TrialEdit, TrimKeepsTheRangeAndUntrimRestoresEveryFrame) {
  const Study s = smallStudy();
  Trial t = s.trials[3];
  const int64_t n = t.samples();
  ASSERT_GT(n, 20);
  trimTrial(t, 5, n - 7, "t");
  EXPECT_TRUE(isTrimmed(t));
  EXPECT_EQ(t.samples(), n - 12);
  EXPECT_EQ(recordedSamples(t), n);
  EXPECT_EQ(trimFirst(t), 5);
  EXPECT_EQ(t.pressure, s.trials[3].pressure.middleRows(5, n - 12));
  EXPECT_EQ(t.accel, s.trials[3].accel.middleRows(5, n - 12));
  // A second trim counts in the recording, not in the first trim's range.
  trimTrial(t, 0, 10, "t");
  EXPECT_EQ(t.pressure, s.trials[3].pressure.topRows(10));
  untrimTrial(t);
  EXPECT_FALSE(isTrimmed(t));
  EXPECT_TRUE(sameSignals(t, s.trials[3]));
  EXPECT_THROW(trimTrial(t, 4, 5, "t"), InputError);  // fewer than 2 frames
  EXPECT_THROW(trimTrial(t, -1, 5, "t"), InputError);
  EXPECT_THROW(trimTrial(t, 0, n + 1, "t"), InputError);
}

TEST(TrialEdit, StudyFileKeepsRawFramesAndFeaturesUseTheTrim) {
  const fs::path dir = scratch("file");
  const std::string path = (dir / "s.h5").string();
  Study s = smallStudy();
  const Study original = s;
  const int64_t n = s.trials[2].samples();
  trimTrial(s.trials[2], 3, n - 4, "t");
  s.trials[5].note = "hand slipped";
  saveStudy(s, path);

  Study loaded = loadStudy(path);
  ASSERT_TRUE(isTrimmed(loaded.trials[2]));
  EXPECT_TRUE(sameSignals(loaded.trials[2], s.trials[2]));
  EXPECT_EQ(recordedPressure(loaded.trials[2]), original.trials[2].pressure);
  EXPECT_EQ(loaded.trials[5].note, "hand slipped");
  EXPECT_FALSE(isTrimmed(loaded.trials[0]));

  // The features are those of the kept range: the same as a study whose trial is just that range.
  Study cut = original;
  cut.trials[2].pressure = original.trials[2].pressure.middleRows(3, n - 7);
  cut.trials[2].accel = original.trials[2].accel.middleRows(3, n - 7);
  const FeatureMatrix a = extractFeatures(loaded), b = extractFeatures(cut),
                      whole = extractFeatures(original);
  EXPECT_EQ(a, b);
  EXPECT_NE(a.row(2), whole.row(2));

  // Untrimmed and re-saved, the file holds the original trial again.
  untrimTrial(loaded.trials[2]);
  saveStudy(loaded, path);
  EXPECT_TRUE(sameSignals(loadStudy(path).trials[2], original.trials[2]));
  fs::remove_all(dir);
}

TEST(TrialEdit, JournalCarriesEditsOfAKilledRecording) {
  const fs::path dir = scratch("journal");
  const std::string path = (dir / "s.h5").string();
  Study base = smallStudy();
  const Trial first = base.trials[0];
  base.trials.clear();
  {
    io::StudyJournal j(path);
    j.study = base;
    j.recording.protocol = "{}";
    j.recording.token = "t";
    j.compact();
    j.addTrial(first);
    io::TrialEdit e;
    e.trim = true;
    e.first = 2;
    e.end = 12;
    e.setNote = true;
    e.note = "late start";
    j.editTrial(first.id, e);
    io::TrialEdit bad;
    bad.trim = true;
    bad.first = 0;
    bad.end = first.samples() + 5;
    EXPECT_THROW(j.editTrial(first.id, bad), InputError);  // refused before it is written
    // Killed here: the edit is only in the journal.
  }
  const Study s = loadStudy(path);
  ASSERT_EQ(s.trials.size(), 1u);
  EXPECT_EQ(s.trials[0].samples(), 10);
  EXPECT_EQ(s.trials[0].pressure, first.pressure.middleRows(2, 10));
  EXPECT_EQ(recordedPressure(s.trials[0]), first.pressure);
  EXPECT_EQ(s.trials[0].note, "late start");

  // Editing the file folds the journal and the edit in, atomically.
  io::TrialEdit undo;
  undo.untrim = true;
  const Trial back = io::editStudyFile(path, first.id, undo);
  EXPECT_TRUE(sameSignals(back, first));
  EXPECT_FALSE(fs::exists(io::journalPath(path)));
  const Study after = loadStudy(path);
  EXPECT_TRUE(sameSignals(after.trials[0], first));
  EXPECT_EQ(after.trials[0].note, "late start");
  fs::remove_all(dir);
}

TEST(TrialEdit, TrimAndAnnotateCommands) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "the touchaffect binary is not built";
  const fs::path dir = scratch("cli");
  const std::string path = (dir / "s.h5").string();
  const Study original = smallStudy();
  saveStudy(original, path);
  const std::string id = original.trials[1].id;
  const int64_t n = original.trials[1].samples();
  const std::string q = "'" + path + "' " + id;

  auto r = ta::testing::runTouchaffect("trim " + q + " --first 4 --last 20", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("frames 4..20 of " + std::to_string(n) + " recorded (trimmed)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(loadStudy(path).trials[1].pressure, original.trials[1].pressure.middleRows(4, 17));
  r = ta::testing::runTouchaffect("annotate " + q + " 'a second touch at the end'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(loadStudy(path).trials[1].note, "a second touch at the end");
  // Every command sees the trimmed trial.
  r = ta::testing::runTouchaffect("info '" + path + "' --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;

  // A range past the trial's end, an unknown trial: exit 1, the file unchanged.
  const std::string before = ta::testing::slurp(path);
  r = ta::testing::runTouchaffect("trim " + q + " --first 0 --last " + std::to_string(n), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(std::to_string(n) + " recorded frames"), std::string::npos) << r.err;
  r = ta::testing::runTouchaffect("trim '" + path + "' nosuchtrial --first 0 --last 3", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nosuchtrial"), std::string::npos) << r.err;
  r = ta::testing::runTouchaffect("trim " + q, dir);  // neither a range nor --undo
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(ta::testing::slurp(path), before);

  r = ta::testing::runTouchaffect("trim " + q + " --undo", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Study back = loadStudy(path);
  EXPECT_TRUE(sameSignals(back.trials[1], original.trials[1]));
  EXPECT_EQ(back.trials[1].note, "a second touch at the end");
  fs::remove_all(dir);
}
