#pragma once
// Trimming a trial after it was recorded, reversibly (docs/formats.md#trims). A trimmed trial's
// pressure and accel hold the kept range — what every feature, view and command uses — and
// `Trial::trimmed` the frames before and after it, so the trial as recorded can always be put
// back together (and is what a study file stores, with the kept range beside it).
#include <cstdint>
#include <string>

#include "core/study.hpp"

namespace ta {

inline constexpr int64_t kMinTrimmedSamples = 2;  // a trial keeps at least this many frames

int64_t recordedSamples(const Trial& t);  // the trial as recorded: head + kept + tail
int64_t trimFirst(const Trial& t);        // first kept frame, counted in the recording
bool isTrimmed(const Trial& t);
SignalMatrix recordedPressure(const Trial& t);
SignalMatrix recordedAccel(const Trial& t);

// Keeps frames [first, end) of the trial as recorded (whatever an earlier trim kept); the whole
// recording clears the trim. Throws InputError(where, ...) unless 0 <= first and
// first + kMinTrimmedSamples <= end <= recordedSamples(t).
void trimTrial(Trial& t, int64_t first, int64_t end, const std::string& where);
void untrimTrial(Trial& t);

}  // namespace ta
