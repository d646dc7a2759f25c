#pragma once
// The study data model: sensors, vocabularies, participants, trials and survey ratings.
// Not tied to the Haptic Creature: any number of pressure channels (56 FSRs, a 10x10 grid, ...),
// with or without an accelerometer, and any emotion or gesture vocabulary.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ta {

// Names of emotions, gestures and participants compare case-insensitively (ASCII).
bool equalsIgnoreCase(const std::string& a, const std::string& b);

// Samples x channels, row-major so one time step is contiguous (what the FSR map reads).
using SignalMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PressureChannel {
  std::string name;    // e.g. "fsr17" or "r3c7"
  std::string region;  // body region, e.g. "back"; "grid" for a flat sensor grid
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // on the body, metres; z = 0 for 2-D layouts
};

struct SensorLayout {
  std::vector<PressureChannel> pressure;
  bool hasAccelerometer = false;
  // When the channels form a regular grid (HAART's 10x10), row-major: channel = row * cols + col.
  int gridRows = 0;
  int gridCols = 0;
  float pressureFullScale = 1023.0f;  // largest reading, for colour scales (10-bit ADC by default)

  int channelCount() const { return int(pressure.size()); }
  bool isGrid() const { return gridRows > 0 && gridCols > 0; }
};

struct Emotion {
  std::string name;  // e.g. "distressed"
  std::string code;  // e.g. "e1"
  // Affect-grid coordinates (docs/method.md#affect-grid): valence -1/0/+1 (column), arousal
  // +1/0/-1 (row).
  int valence = 0;
  int arousal = 0;
};

// The frames a trim keeps out of the analysis (core/study_edit.hpp): the trial as recorded is
// these head rows, then the trial's kept rows, then these tail rows. Nothing recorded is dropped.
struct TrimmedFrames {
  SignalMatrix headPressure, headAccel;  // accel: 0 x 3 without an accelerometer
  SignalMatrix tailPressure, tailAccel;
};

struct Trial {
  std::string id;
  int participant = -1;   // index into Study::participants
  int emotion = -1;       // index into Study::emotions, -1 when the study has no emotion labels
  int gesture = -1;       // index into Study::gestures, -1 when unlabelled
  double sampleRate = 0;  // Hz, > 0
  SignalMatrix pressure;  // T x channelCount
  SignalMatrix accel;     // T x 3 (same rate as pressure), or 0 x 3 without an accelerometer
  std::map<std::string, std::string> conditions;  // e.g. {"substrate": "foam", "cover": "fur"}
  // A trim: pressure/accel hold the kept range, these the rest (null: the trial as recorded).
  std::shared_ptr<const TrimmedFrames> trimmed;
  std::string note;  // free-text annotation

  int64_t samples() const { return pressure.rows(); }
  double duration() const { return sampleRate > 0 ? double(pressure.rows()) / sampleRate : 0.0; }
};

// Likelihood ratings 1..5 of performing each survey gesture while feeling each emotion.
// The survey may rate more gestures than were kept for recording (the paper rated 30, kept 26).
struct Survey {
  std::vector<std::string> gestures;  // survey gesture vocabulary
  // ratings[(p * emotions + e) * gestures.size() + g], 0 = not rated.
  std::vector<uint8_t> ratings;
  int participants = 0;
  int emotions = 0;

  bool empty() const { return ratings.empty(); }
  uint8_t rating(int p, int e, int g) const {
    return ratings[(size_t(p) * emotions + e) * gestures.size() + g];
  }
  uint8_t& rating(int p, int e, int g) {
    return ratings[(size_t(p) * emotions + e) * gestures.size() + g];
  }
  void resize(int participantCount, int emotionCount, std::vector<std::string> gestureNames) {
    participants = participantCount;
    emotions = emotionCount;
    gestures = std::move(gestureNames);
    ratings.assign(size_t(participants) * emotions * gestures.size(), 0);
  }
};

struct Study {
  std::string name;         // shown in the UI, e.g. "simulated (seed 1)"
  std::string description;  // provenance: where it came from, which generator/settings
  SensorLayout layout;
  std::vector<Emotion> emotions;      // may be empty (HAART has no emotion labels)
  bool emotionsOnAffectGrid = false;  // the 9 emotions of docs/method.md, in e1..e9 order
  std::vector<std::string> gestures;
  std::vector<std::string> participants;  // ids, e.g. "P01"
  std::vector<Trial> trials;
  Survey survey;
  double nominalSampleRate = 0;  // Hz; every trial's rate for recorded studies

  int emotionIndex(const std::string& nameOrCode) const;  // -1 if unknown
  int gestureIndex(const std::string& name) const;        // -1 if unknown (case-insensitive)
  int participantIndex(const std::string& id) const;      // -1 if unknown
};

// The vocabularies of docs/method.md (affect grid, gestures).
std::vector<Emotion> affectGridEmotions();         // e1..e9 with grid coordinates
const std::vector<std::string>& paperGestures();   // the 26 recorded gestures, upper case
const std::vector<std::string>& surveyGestures();  // the 30 surveyed: the 26 plus 4 dropped

// The largest sample magnitude a study may hold: every feature of a trial whose samples are within
// +-kMaxSampleMagnitude is finite in float32 (FLT_MAX ~ 3.4e38). With B = 1e12 and T samples:
// mean, median, min, max <= B; variance <= 2 B^2 = 2e24 (divisor T - 1, T >= 2); total variation
// <= 2 B T; spectral magnitudes <= T B, and the Bluestein transform's intermediates of a length
// without small factors stay below m^2 T B (m < 4 T) = 1.6e37 for T up to 1e8 samples; the grid
// features' frame sums <= C B for C channels, their spectra in double.
inline constexpr float kMaxSampleMagnitude = 1e12f;
// Why a sample cannot be stored (not finite, or beyond the bound), or "" when it can.
std::string sampleProblem(float value);

// Structural checks every loader runs before handing a study out (never half-loaded):
// labels in range, shapes consistent, finite samples within +-kMaxSampleMagnitude, positive
// rates, unique trial ids. Throws InputError naming `source`, the trial and the channel.
void validateStudy(const Study& study, const std::string& source);

// A human summary used by `touchaffect info`.
struct StudySummary {
  int participants = 0;
  int trials = 0;
  std::vector<int> trialsPerEmotion;
  std::vector<int> trialsPerGesture;
  double meanDuration = 0, sdDuration = 0, minDuration = 0, maxDuration = 0;
  int channels = 0;
  bool accelerometer = false;
  int surveyRatings = 0;  // non-zero ratings
  int surveyCells = 0;    // participant x emotion x gesture cells
};
StudySummary summarize(const Study& study);

}  // namespace ta
