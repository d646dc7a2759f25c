#pragma once
// The native study file: HDF5, a documented and versioned layout (docs/formats.md) that h5py and
// MATLAB open directly. All trials live in one concatenated dataset per signal plus per-trial
// index arrays, which loads a full-size study (2,474 trials) in a fraction of a second.
#include <cstdint>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta::io {

inline constexpr const char* kStudyFormatName = "touchaffect-study";
inline constexpr int kStudyFormatVersion = 1;

// What a recorded study (`touchaffect record`, docs/recording.md) keeps beside its trials: the
// protocol it ran, its log, and how far the journal beside the file is folded into it.
struct RecordingInfo {
  std::string protocol;             // the protocol's JSON
  std::string token;                // names the journal that belongs to this file
  int64_t journalThrough = 0;       // journal records numbered <= this are already in the file
  std::vector<std::string> events;  // one JSON object per entry: trials' frames, input problems

  bool empty() const { return token.empty(); }
};

struct SaveOptions {
  // gzip level 0..9 (with the shuffle filter) for the trial datasets; 0 = uncompressed, which
  // loads fastest. Level 1 typically halves the file of integer-valued (ADC) pressure data.
  int compression = 0;
  const RecordingInfo* recording = nullptr;  // a recorded study's /recording group
};

// Writes atomically (temporary file, then rename). Throws std::runtime_error on I/O failure.
void saveStudy(const Study& study, const std::string& path, const SaveOptions& options = {});

// Reads and validates a study file. Throws InputError naming the file and the HDF5 path on a
// missing, truncated, foreign, newer-version or inconsistent file; never returns a partial study.
// A recorded study's journal beside the file (io/study_journal) is folded in.
Study loadStudy(const std::string& path);
// The study and, for a recorded one, its RecordingInfo (empty token otherwise), journal folded.
Study loadStudy(const std::string& path, RecordingInfo& recording);

// True when the file starts with the HDF5 signature (cheap sniffing, no HDF5 call).
bool looksLikeHdf5(const std::string& path);

}  // namespace ta::io
