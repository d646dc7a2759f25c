#pragma once
// Fuzz targets for a recording's inputs: the protocol file (io/protocol_file.hpp) and the journal
// beside a recorded study (io/study_journal.hpp), folded into a study as every reader does.
#include <string>
#include <string_view>

#include "core/recording/protocol.hpp"
#include "io/protocol_file.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"
#include "tests/fuzz/common.hpp"
#include "tests/fuzz/target_csv.hpp"  // checkStudy

namespace ta::fuzz {

inline void fuzzProtocol(std::string_view data) {
  const Protocol p = io::parseProtocol(std::string(data), "fuzz.json");
  TA_FUZZ_CHECK(!p.emotions.empty() && !p.performedGestures().empty());
  TA_FUZZ_CHECK(p.scaleMin >= 1 && p.scaleMax <= 5 && p.scaleMin < p.scaleMax);
  // The canonical form reads back as the same protocol.
  TA_FUZZ_CHECK(io::protocolToJson(io::parseProtocol(io::protocolToJson(p), "canonical")) ==
                io::protocolToJson(p));
}

// The bytes are the journal of a recorded study of the paper's protocol (token "fuzz") with one
// participant, P01.
inline void fuzzJournal(std::string_view data) {
  const Protocol protocol = io::paperProtocol();
  Study study = emptyStudyFor(protocol, io::layoutFor(protocol.sensors));
  study.participants = {"P01"};
  study.survey.resize(1, int(protocol.emotions.size()), protocol.surveyGestureNames());
  io::RecordingInfo recording;
  recording.token = "fuzz";
  const std::string studyPath = writeScratch("study.h5", "");
  writeScratch("study.h5.journal", data);
  io::foldJournal(study, recording, studyPath);
  validateStudy(study, "folded journal");
  checkStudy(study);
}

}  // namespace ta::fuzz
