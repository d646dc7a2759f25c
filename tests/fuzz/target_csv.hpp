#pragma once
// Fuzz targets for the CSV study import (io/csv_reader.hpp, io/csv_import.hpp): the raw CSV
// reader, one trial CSV, a manifest with its trial files, the survey and the layout.
// A parser that returns must return something whole: finite samples, consistent shapes, a Study
// that passes validateStudy.
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/study.hpp"
#include "io/csv_import.hpp"
#include "io/csv_reader.hpp"
#include "tests/fuzz/common.hpp"

namespace ta::fuzz {

// The loader promised a validated study: re-validating must not throw.
inline void checkStudy(const Study& study) {
  try {
    validateStudy(study, "fuzz");
  } catch (const InputError& e) {
    throw InvariantViolation(std::string("loaded study fails validation: ") + e.what());
  }
  for (const Trial& t : study.trials) {
    TA_FUZZ_CHECK(t.pressure.allFinite() && t.accel.allFinite());
    TA_FUZZ_CHECK(t.sampleRate > 0 && std::isfinite(t.sampleRate));
  }
}

// A fresh directory for one input's files (no file from the previous input may satisfy this one).
inline std::filesystem::path freshDir(const std::string& name) {
  const auto dir = scratchDir() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeIn(const std::filesystem::path& dir, const std::string& name,
                    std::string_view bytes) {
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline void fuzzCsvReader(std::string_view data) {
  io::CsvReader reader("fuzz.csv", std::string(data));
  io::CsvHeader header;
  int lastLine = 0;
  for (int row = 0; reader.next() && row < 100000; ++row) {
    TA_FUZZ_CHECK(reader.line() > lastLine);
    lastLine = reader.line();
    if (row == 0) {
      header = io::CsvHeader(reader);
      TA_FUZZ_CHECK(header.size() == reader.size());
      for (size_t i = 0; i < header.size(); ++i)
        TA_FUZZ_CHECK(header.find(header.names()[i]) >= 0);
      continue;
    }
    for (size_t c = 0; c < reader.size() && c < 64; ++c) {
      float f = 0;
      if (io::tryParseFloat(reader[c], f)) TA_FUZZ_CHECK(std::isfinite(f));
      // The throwing parsers on a few cells only: an exception per cell made this target
      // 50x slower than the reader it is meant to fuzz.
      if (row > 8 || c > 3) continue;
      try {
        const double d = io::parseDouble(reader[c], reader.where(c, "x"));
        TA_FUZZ_CHECK(std::isfinite(d));
      } catch (const InputError&) {
      }
      try {
        io::parseInteger(reader[c], reader.where(c));
      } catch (const InputError&) {
      }
    }
  }
}

inline void fuzzTrialCsv(std::string_view data) {
  const std::string path = writeScratch("trial.csv", data);
  const io::TrialCsv t = io::readTrialCsv(path);
  TA_FUZZ_CHECK(t.pressure.rows() > 0);
  TA_FUZZ_CHECK(size_t(t.pressure.cols()) == t.pressureChannels.size());
  TA_FUZZ_CHECK(t.sampleRate > 0 && std::isfinite(t.sampleRate));
  TA_FUZZ_CHECK(t.pressure.allFinite());
  if (t.hasAccelerometer) {
    TA_FUZZ_CHECK(t.accel.rows() == t.pressure.rows() && t.accel.cols() == 3);
    TA_FUZZ_CHECK(t.accel.allFinite());
  } else {
    TA_FUZZ_CHECK(t.accel.size() == 0);
  }
}

// Sections (see splitSections): manifest.csv, then up to four files a.csv..d.csv the manifest may
// name, then survey.csv and layout.csv when present.
inline void fuzzManifest(std::string_view data) {
  const auto sections = splitSections(data, 7);
  const auto dir = freshDir("manifest");
  writeIn(dir, "manifest.csv", sections[0]);
  static const char* kNames[] = {"a.csv", "b.csv", "c.csv", "d.csv"};
  for (size_t i = 1; i < sections.size() && i <= 4; ++i)
    writeIn(dir, kNames[i - 1], sections[i]);
  io::ImportOptions options;
  options.threads = 1;
  if (sections.size() > 5) {
    writeIn(dir, "survey.csv", sections[5]);
    options.surveyPath = (dir / "survey.csv").string();
  }
  if (sections.size() > 6) {
    writeIn(dir, "layout.csv", sections[6]);
    options.layoutPath = (dir / "layout.csv").string();
  }
  // The vocabulary mode comes from the manifest's length, so both are exercised.
  options.deriveVocabulary = sections[0].size() % 2 == 1;
  checkStudy(io::importManifest((dir / "manifest.csv").string(), options));
}

// A fixed, valid two-trial study whose survey or layout the fuzzer supplies.
inline const char* kFixtureManifest =
    "trial_id,participant,emotion,gesture,file\n"
    "t1,P01,e1,STROKE,a.csv\n"
    "t2,P02,relaxed,pat,b.csv\n";
inline const char* kFixtureTrial =
    "time,head,back,left,right,acc_x,acc_y,acc_z\n"
    "0.00,1,2,3,4,0.1,0.2,1.0\n"
    "0.02,5,6,7,8,0.1,0.2,1.0\n"
    "0.04,9,10,11,12,0.1,0.2,1.0\n";

inline std::filesystem::path writeFixture(const std::string& name) {
  const auto dir = freshDir(name);
  writeIn(dir, "manifest.csv", kFixtureManifest);
  writeIn(dir, "a.csv", kFixtureTrial);
  writeIn(dir, "b.csv", kFixtureTrial);
  return dir;
}

inline void fuzzSurvey(std::string_view data) {
  const auto dir = writeFixture("survey");
  writeIn(dir, "survey.csv", data);
  io::ImportOptions options;
  options.threads = 1;
  options.surveyPath = (dir / "survey.csv").string();
  options.deriveVocabulary = data.size() % 2 == 1;
  const Study study = io::importManifest((dir / "manifest.csv").string(), options);
  checkStudy(study);
  const Survey& s = study.survey;
  TA_FUZZ_CHECK(s.ratings.size() == size_t(s.participants) * s.emotions * s.gestures.size());
  for (uint8_t r : s.ratings)
    TA_FUZZ_CHECK(r <= 5);
}

inline void fuzzLayout(std::string_view data) {
  const auto dir = writeFixture("layout");
  writeIn(dir, "layout.csv", data);
  io::ImportOptions options;
  options.threads = 1;
  options.layoutPath = (dir / "layout.csv").string();
  const Study study = io::importManifest((dir / "manifest.csv").string(), options);
  checkStudy(study);
  TA_FUZZ_CHECK(study.layout.channelCount() == 4);
  for (const PressureChannel& c : study.layout.pressure)
    TA_FUZZ_CHECK(c.position.allFinite());
}

}  // namespace ta::fuzz
