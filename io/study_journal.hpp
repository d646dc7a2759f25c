#pragma once
// The recording journal (docs/recording.md#commit): an append-only file beside a recorded study
// (STUDY.h5.journal) holding what was recorded since the study file was last rewritten:
// participants, survey answers, trials, events. Each record is written whole and synced before
// the next; a record is "MAGIC u32 length u32 crc32 payload", so a reader takes every record up to
// the first torn or damaged one and ignores the rest: a process killed in the middle of a write
// loses at most the record being written. loadStudy() folds the journal in, so every command sees
// every committed trial; the recorder folds it into the study file (one atomic rewrite) when it
// starts and when the protocol ends, and numbers records so a record is never applied twice.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/study.hpp"
#include "io/study_h5.hpp"

namespace ta::io {

std::string journalPath(const std::string& studyPath);  // STUDY.h5.journal

// An edit of a recorded trial: a trim, putting it back whole, a note; any of them.
struct TrialEdit {
  bool trim = false;  // keep frames [first, end) of the recording
  int64_t first = 0, end = 0;
  bool untrim = false;  // the whole recording again
  bool setNote = false;
  std::string note;
};
// Applies `edit` to the trial `trialId` of `study`; InputError(where, ...) when there is no such
// trial or the range does not fit it.
void applyTrialEdit(Study& study, const std::string& trialId, const TrialEdit& edit,
                    const std::string& where);

// Applies the journal's records numbered above recording.journalThrough (and sets it to the last
// applied). Returns false when there is no journal or it belongs to another study (token).
// Throws InputError naming the journal and record when a complete record does not fit the study.
bool foldJournal(Study& study, RecordingInfo& recording, const std::string& studyPath);

// The parts of a journal file, for tests and the fuzzer: how many whole records it holds and
// where the torn tail (if any) starts.
struct JournalScan {
  int records = 0;
  uint64_t validBytes = 0;
  uint64_t fileBytes = 0;
};
JournalScan scanJournal(const std::string& path);

// The writer, owned by one recorder. Opening takes an exclusive lock (flock) on the journal, so a
// second recorder on the same study is refused. `compact` folds the journal into the study file.
class StudyJournal {
 public:
  // Locks the journal of `studyPath` (created if missing). Throws InputError when another process
  // holds it, std::runtime_error on I/O failure.
  explicit StudyJournal(const std::string& studyPath);
  ~StudyJournal();
  StudyJournal(const StudyJournal&) = delete;
  StudyJournal& operator=(const StudyJournal&) = delete;

  // The study and recording this journal appends to (updated by every add, the way foldJournal
  // would: what the recorder holds is what a reader folds in).
  Study study;
  RecordingInfo recording;

  // Rewrites the study file from `study` and `recording` (atomically), then empties the journal
  // and starts it again for recording.token, numbering on from recording.journalThrough.
  void compact();
  // Rewrites the study file and removes the journal (the recording is over).
  void close();

  // Each add is one synced record.
  void addParticipant(const std::string& id);
  void addSurvey(int participant, int emotion, const std::vector<uint8_t>& ratings);
  // `infoJson` (an object) is logged with the trial as a "trial" event, in the same record.
  void addTrial(Trial trial, const std::string& infoJson = "");
  void discardTrial(const std::string& trialId);
  // Trims a trial to frames [first, end) of its recording (core/study_edit), or puts it back
  // whole when `first` < 0; and/or sets its note. Throws InputError for an unknown trial or range.
  void editTrial(const std::string& trialId, const TrialEdit& edit);
  void addEvent(const std::string& eventJson);

  double lastAppendSeconds() const { return lastAppendSeconds_; }
  bool sync = true;  // fdatasync each record (off only for benchmarks of the write itself)

 private:
  void add(const nlohmann::json& header, const std::vector<float>& values);
  void append(const std::string& header, const std::vector<float>& values);
  std::string studyPath_, path_;
  int fd_ = -1;
  int64_t seq_ = 0;
  double lastAppendSeconds_ = 0;
};

}  // namespace ta::io
