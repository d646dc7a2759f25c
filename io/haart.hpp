#pragma once
// HAART (Cang et al., ICMI 2015; Touch Challenge '15): raw 10x10 pressure-grid recordings.
// A folder holds manifest.csv (file,participant,substrate,cover,gesture,challenge_split,n_frames)
// and gzip'd CSV files of 10 integer columns, 10 lines per frame (grid rows 1..10), inverted 10-bit
// counts (1023 = no pressure) at 54 frames/s, no timestamps. See docs/haart.md.
#include <string>
#include <string_view>
#include <vector>

#include "core/study.hpp"

namespace ta::io {

struct HaartOptions {
  // Frames kept per recording; 0 keeps every frame. HAART's captures are 10 s (540 frames); three
  // files run longer (1080, 778, 810 frames) and the creator's scripts read only their first 5400
  // lines, so by default we do the same and every trial has the same duration.
  int maxFrames = 540;
  int threads = 0;  // decompress and parse files on this many threads (0 = hardware concurrency)
};

inline constexpr int kHaartGridSize = 10;
inline constexpr double kHaartSampleRate = 54.0;

// The 7 HAART gestures, in the order of the issue: notouch, constant, pat, rub, scratch, stroke,
// tickle.
const std::vector<std::string>& haartGestures();
const std::vector<std::string>& haartSubstrates();  // none, foam, curve
const std::vector<std::string>& haartCovers();      // none, short, long, fur

// True when `dir` is a directory whose manifest.csv header has HAART's columns.
bool isHaartFolder(const std::string& dir);

// Loads a whole HAART folder into a validated Study (100 grid channels, no accelerometer,
// gesture labels, participants sorted P1..P10 numerically, conditions substrate / cover /
// challenge_split). Throws InputError naming file, line and column for any malformed input.
Study loadHaart(const std::string& dir, const HaartOptions& options = {});

// Pieces, exposed for tests.

// Decompresses a gzip file whole; a file without the gzip magic bytes (1f 8b) is read as the
// plain text it is.
// InputError naming the file on a corrupt or truncated stream.
std::string readGzipFile(const std::string& path);

// Parses one recording's text into frames x 100 pressure values (1023 - count). `source` names
// the file in errors; `maxFrames` (0 = all) stops after that many frames, once the whole text has
// been checked. Errors: wrong column count, non-integer cell, value outside 0..1023, and a last
// frame cut short (line count not a multiple of 10).
SignalMatrix parseHaartFrames(std::string_view text, const std::string& source, int maxFrames = 0);

}  // namespace ta::io
