#pragma once
// Every fuzz target, by name (fuzz_NAME.cpp; corpus in corpus/NAME, findings in regressions/NAME).
#include <vector>

#include "tests/fuzz/common.hpp"
#include "tests/fuzz/target_csv.hpp"
#include "tests/fuzz/target_files.hpp"
#include "tests/fuzz/target_models.hpp"
#include "tests/fuzz/target_recording.hpp"
#include "tests/fuzz/target_stream.hpp"

namespace ta::fuzz {

struct Target {
  const char* name;
  TargetFn fn;
};

inline std::vector<Target> allTargets() {
  return {
      {"csv_reader", fuzzCsvReader},
      {"trial_csv", fuzzTrialCsv},
      {"manifest", fuzzManifest},
      {"survey", fuzzSurvey},
      {"layout", fuzzLayout},
      {"study_h5", fuzzStudyH5},
      {"haart_frames", fuzzHaartFrames},
      {"haart_folder", fuzzHaartFolder},
      {"loss_matrix", fuzzLossMatrix},
      {"stream_binary", fuzzStreamBinary},
      {"stream_text", fuzzStreamText},
      {"forest", fuzzForest},
      {"live_model", fuzzLiveModel},
      {"protocol", fuzzProtocol},
      {"journal", fuzzJournal},
  };
}

}  // namespace ta::fuzz
