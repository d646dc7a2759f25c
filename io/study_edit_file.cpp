#include "io/study_edit_file.hpp"

#include <algorithm>

#include "io/study_h5.hpp"

namespace ta::io {
namespace {

Trial trialOf(const Study& s, const std::string& id) {
  return *std::find_if(s.trials.begin(), s.trials.end(),
                       [&](const Trial& t) { return t.id == id; });
}

}  // namespace

Trial editStudyFile(const std::string& path, const std::string& trialId, const TrialEdit& edit) {
  RecordingInfo recording;
  Study study = loadStudy(path, recording);
  if (recording.empty()) {
    applyTrialEdit(study, trialId, edit, path);
    saveStudy(study, path);
    return trialOf(study, trialId);
  }
  StudyJournal journal(path);  // refuses while a recorder writes this study
  journal.study = loadStudy(path, journal.recording);
  journal.editTrial(trialId, edit);
  journal.close();  // folded into the file, atomically; the journal is removed
  return trialOf(journal.study, trialId);
}

}  // namespace ta::io
