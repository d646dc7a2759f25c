#include "core/live/truth.hpp"

#include <cstdlib>
#include <limits>

#include "core/live/recognizer.hpp"

namespace ta {

void TruthVotes::add(const std::optional<FrameTruth>& label) {
  if (!label) return;
  for (auto& [truth, count] : counts_)
    if (truth == *label) {
      ++count;
      return;
    }
  counts_.emplace_back(*label, 1);
}

std::optional<FrameTruth> TruthVotes::winner() const {
  const std::pair<FrameTruth, int>* best = nullptr;
  for (const auto& c : counts_)
    if (!best || c.second > best->second) best = &c;
  if (!best) return std::nullopt;
  return best->first;
}

const char* verdictName(Verdict v) {
  switch (v) {
    case Verdict::Right:
      return "right";
    case Verdict::NearMiss:
      return "near miss";
    case Verdict::Wrong:
      return "wrong";
    case Verdict::Unknown:
      break;
  }
  return "";
}

Verdict emotionVerdict(const LiveModel& model, int decided, int truth) {
  const int n = int(model.emotions.size());
  if (decided < 0 || decided >= n || truth < 0 || truth >= n) return Verdict::Unknown;
  if (decided == truth) return Verdict::Right;
  if (!model.emotionsOnAffectGrid) return Verdict::Wrong;
  const Emotion& d = model.emotions[size_t(decided)];
  const Emotion& t = model.emotions[size_t(truth)];
  const int dist = std::max(std::abs(d.valence - t.valence), std::abs(d.arousal - t.arousal));
  return dist <= 1 ? Verdict::NearMiss : Verdict::Wrong;
}

Verdict gestureVerdict(const LiveModel& model, int decided, int truth) {
  const int n = int(model.gestures.size());
  if (decided < 0 || decided >= n || truth < 0 || truth >= n) return Verdict::Unknown;
  return decided == truth ? Verdict::Right : Verdict::Wrong;
}

void LiveScore::add(Verdict emotion, Verdict gesture) {
  ++decisions;
  if (emotion != Verdict::Unknown) {
    ++emotionScored;
    emotionRight += emotion == Verdict::Right;
    emotionNearMiss += emotion == Verdict::NearMiss;
  }
  if (gesture != Verdict::Unknown) {
    ++gestureScored;
    gestureRight += gesture == Verdict::Right;
  }
}

double LiveScore::emotionAccuracy() const {
  return emotionScored ? double(emotionRight) / emotionScored
                       : std::numeric_limits<double>::quiet_NaN();
}

double LiveScore::gestureAccuracy() const {
  return gestureScored ? double(gestureRight) / gestureScored
                       : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ta
