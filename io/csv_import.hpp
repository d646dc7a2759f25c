#pragma once
// Importing a researcher's own recordings from CSV files (formats in docs/formats.md):
//   manifest.csv  trial_id,participant,emotion,gesture,file[,condition columns...]
//   trial CSV     time,<pressure channels...>[,acc_x,acc_y,acc_z], one row per sample
//   layout.csv    channel,region,x,y[,z]              (optional)
//   survey.csv    participant,emotion,gesture,rating  (optional, ratings 1..5)
// The result is a complete, validated Study or an InputError naming file:line and column.
#include <optional>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta::io {

struct ImportOptions {
  std::optional<std::string> surveyPath;
  std::optional<std::string> layoutPath;
  // Vocabularies the labels must belong to (case-insensitive; emotions by name or code).
  std::vector<Emotion> emotions = affectGridEmotions();
  std::vector<std::string> gestures = paperGestures();
  // Gestures the survey may rate beyond `gestures` (the paper surveyed 30 and recorded 26).
  std::vector<std::string> surveyOnlyGestures = {"CONSTRAIN", "PINCH", "SHAKE", "SLAP"};
  // Take the vocabularies from the labels found instead (first-seen order; emotions then have no
  // affect-grid coordinates). The survey's extra gestures are then taken from the survey file.
  bool deriveVocabulary = false;
  // Time steps may deviate this much (relative) from the trial's mean step, and trial rates this
  // much from the first trial's rate.
  double sampleRateTolerance = 0.01;
  // Parse trial files on this many threads (0 = hardware concurrency).
  int threads = 0;
  std::string name;  // study name; default: the manifest's directory name
};

Study importManifest(const std::string& manifestPath, const ImportOptions& options = {});

// Pieces, exposed for tests and other importers.

// One trial CSV: samples and the column names found. Rate derived from the time column.
struct TrialCsv {
  std::vector<std::string> pressureChannels;
  bool hasAccelerometer = false;
  double sampleRate = 0;
  SignalMatrix pressure;
  SignalMatrix accel;
};
TrialCsv readTrialCsv(const std::string& path, double sampleRateTolerance = 0.01);

// Positions for channels named in a layout CSV; every channel must appear exactly once.
void readLayoutCsv(const std::string& path, SensorLayout& layout);
// Positions when no layout file is given: a near-square grid, 1 cm apart, region "unknown".
void assignDefaultPositions(SensorLayout& layout);

}  // namespace ta::io
