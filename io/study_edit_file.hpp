#pragma once
// Editing a study file's trials in place (`touchaffect trim`, `touchaffect annotate`): a trim or a
// note, written atomically. A recorded study's edit goes through its journal (io/study_journal),
// so an edit is refused while a recorder holds the study and is never lost to a recorder's rewrite.
#include <string>

#include "io/study_journal.hpp"

namespace ta::io {

// Applies `edit` to trial `trialId` of the study file at `path` and rewrites the file atomically.
// Returns the edited trial. Throws InputError (no such file or trial, a range that does not fit,
// a recording in progress) and std::runtime_error (I/O).
Trial editStudyFile(const std::string& path, const std::string& trialId, const TrialEdit& edit);

}  // namespace ta::io
