#include "core/study.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/error.hpp"

namespace ta {

bool equalsIgnoreCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

namespace {}  // namespace

int Study::emotionIndex(const std::string& nameOrCode) const {
  for (size_t i = 0; i < emotions.size(); ++i) {
    if (equalsIgnoreCase(emotions[i].name, nameOrCode) ||
        equalsIgnoreCase(emotions[i].code, nameOrCode))
      return int(i);
  }
  return -1;
}

int Study::gestureIndex(const std::string& gestureName) const {
  for (size_t i = 0; i < gestures.size(); ++i)
    if (equalsIgnoreCase(gestures[i], gestureName)) return int(i);
  return -1;
}

int Study::participantIndex(const std::string& id) const {
  for (size_t i = 0; i < participants.size(); ++i)
    if (participants[i] == id) return int(i);
  return -1;
}

std::vector<Emotion> affectGridEmotions() {
  // docs/method.md#affect-grid: rows high/medium/low arousal, columns negative/neutral/positive
  // valence.
  return {
      {"distressed", "e1", -1, 1}, {"aroused", "e2", 0, 1}, {"excited", "e3", 1, 1},
      {"miserable", "e4", -1, 0},  {"neutral", "e5", 0, 0}, {"pleased", "e6", 1, 0},
      {"depressed", "e7", -1, -1}, {"sleepy", "e8", 0, -1}, {"relaxed", "e9", 1, -1},
  };
}

const std::vector<std::string>& paperGestures() {
  static const std::vector<std::string> names = {
      "CONTACT", "CRADLE",  "FINGER IDLY", "GRAB",  "HOLD",  "HUG",    "KISS", "LIFT",   "MESSAGE",
      "NUZZLE",  "PAT",     "PICK",        "POKE",  "PRESS", "PULL",   "PUSH", "ROCK",   "RUB",
      "SCRATCH", "SQUEEZE", "STROKE",      "SWING", "TAP",   "TICKLE", "TOSS", "TREMBLE"};
  return names;
}

const std::vector<std::string>& surveyGestures() {
  // The paper surveyed 30 gestures of the Haptic Creature touch dictionary and dropped the 4
  // least performed; it does not name them. We take four dictionary gestures absent from the 26.
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all = paperGestures();
    for (const char* dropped : {"CONSTRAIN", "PINCH", "SHAKE", "SLAP"})
      all.emplace_back(dropped);
    return all;
  }();
  return names;
}

namespace {

// Every sample finite and within +-kMaxSampleMagnitude; otherwise names the first one that is not.
void checkSampleMagnitudes(const SignalMatrix& m, const SensorLayout& layout, bool accelerometer,
                           const std::string& where) {
  if ((m.array().abs() <= kMaxSampleMagnitude).all()) return;  // NaN fails the comparison too
  static const char* const kAxes[] = {"acc_x", "acc_y", "acc_z"};
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      const std::string problem = sampleProblem(m(r, c));
      if (problem.empty()) continue;
      const std::string channel = accelerometer ? (c < 3 ? kAxes[c] : "accelerometer")
                                  : size_t(c) < layout.pressure.size()
                                      ? layout.pressure[size_t(c)].name
                                      : "pressure " + std::to_string(c + 1);
      throw InputError(where + ", channel '" + channel + "', sample " + std::to_string(r + 1),
                       problem);
    }
}

}  // namespace

std::string sampleProblem(float value) {
  if (std::abs(value) <= kMaxSampleMagnitude) return "";
  if (!std::isfinite(value))
    return std::string(std::isnan(value) ? "NaN" : "Inf") + " sample; expected a finite number";
  char text[64];
  std::snprintf(text, sizeof text, "value %g is beyond +-%g", double(value),
                double(kMaxSampleMagnitude));
  return std::string(text) + ", the largest sample magnitude whose features stay finite";
}

void validateStudy(const Study& study, const std::string& source) {
  const int channels = study.layout.channelCount();
  if (channels <= 0) throw InputError(source, "the sensor layout has no pressure channels");
  if (study.layout.isGrid() && study.layout.gridRows * study.layout.gridCols != channels)
    throw InputError(source, "grid of " + std::to_string(study.layout.gridRows) + "x" +
                                 std::to_string(study.layout.gridCols) + " does not match " +
                                 std::to_string(channels) + " pressure channels");
  std::set<std::string> ids;
  for (size_t i = 0; i < study.trials.size(); ++i) {
    const Trial& t = study.trials[i];
    const std::string where = source + ", trial '" + t.id + "'";
    if (!ids.insert(t.id).second) throw InputError(where, "duplicate trial id");
    if (t.participant < 0 || t.participant >= int(study.participants.size()))
      throw InputError(where, "participant index out of range");
    if (t.emotion < -1 || t.emotion >= int(study.emotions.size()))
      throw InputError(where, "emotion index out of range");
    if (t.gesture < -1 || t.gesture >= int(study.gestures.size()))
      throw InputError(where, "gesture index out of range");
    if (!(t.sampleRate > 0) || !std::isfinite(t.sampleRate))
      throw InputError(where, "sample rate must be a positive number of Hz");
    if (t.pressure.rows() == 0) throw InputError(where, "trial has no samples");
    if (t.pressure.cols() != channels)
      throw InputError(where, "expected " + std::to_string(channels) + " pressure channels, got " +
                                  std::to_string(t.pressure.cols()));
    if (study.layout.hasAccelerometer) {
      if (t.accel.rows() != t.pressure.rows() || t.accel.cols() != 3)
        throw InputError(where, "accelerometer must be " + std::to_string(t.pressure.rows()) +
                                    " x 3 like the pressure samples");
    } else if (t.accel.size() != 0) {
      throw InputError(where, "accelerometer samples in a study without an accelerometer");
    }
    checkSampleMagnitudes(t.pressure, study.layout, false, where);
    checkSampleMagnitudes(t.accel, study.layout, true, where);
  }
  const Survey& s = study.survey;
  if (!s.empty()) {
    if (s.ratings.size() != size_t(s.participants) * s.emotions * s.gestures.size())
      throw InputError(source + ", survey", "ratings array does not match its dimensions");
    for (size_t i = 0; i < s.ratings.size(); ++i)
      if (s.ratings[i] > 5) throw InputError(source + ", survey", "rating outside 1..5");
  }
}

StudySummary summarize(const Study& study) {
  StudySummary s;
  s.participants = int(study.participants.size());
  s.trials = int(study.trials.size());
  s.trialsPerEmotion.assign(study.emotions.size(), 0);
  s.trialsPerGesture.assign(study.gestures.size(), 0);
  s.channels = study.layout.channelCount();
  s.accelerometer = study.layout.hasAccelerometer;
  double sum = 0, sumSq = 0;
  s.minDuration = study.trials.empty() ? 0 : 1e300;
  for (const Trial& t : study.trials) {
    if (t.emotion >= 0) ++s.trialsPerEmotion[t.emotion];
    if (t.gesture >= 0) ++s.trialsPerGesture[t.gesture];
    const double d = t.duration();
    sum += d;
    sumSq += d * d;
    s.minDuration = std::min(s.minDuration, d);
    s.maxDuration = std::max(s.maxDuration, d);
  }
  if (s.trials > 0) {
    s.meanDuration = sum / s.trials;
    s.sdDuration = s.trials > 1
                       ? std::sqrt(std::max(0.0, (sumSq - sum * sum / s.trials) / (s.trials - 1)))
                       : 0.0;
  }
  s.surveyCells = int(study.survey.ratings.size());
  s.surveyRatings = int(std::count_if(study.survey.ratings.begin(), study.survey.ratings.end(),
                                      [](uint8_t r) { return r != 0; }));
  return s;
}

}  // namespace ta
