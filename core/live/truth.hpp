#pragma once
// Scoring live decisions against the true labels a labelled stream carries (docs/live.md, "True
// labels"): the label of a touch is the one most of its frames carry, and the Live view keeps a
// running tally of its decisions against them (right, near miss on the affect grid, wrong).
#include <optional>
#include <utility>
#include <vector>

#include "core/live/stream_protocol.hpp"

namespace ta {

struct LiveModel;

// Votes of a touch's frames for their labels: frames without one do not vote; the winner is the
// label most frames carry (a tie goes to the label seen first).
class TruthVotes {
 public:
  void add(const std::optional<FrameTruth>& label);
  std::optional<FrameTruth> winner() const;

 private:
  std::vector<std::pair<FrameTruth, int>> counts_;  // a touch spans one or two labels
};

enum class Verdict { Unknown, Right, NearMiss, Wrong };
const char* verdictName(Verdict v);  // "", "right", "near miss", "wrong"

// The decided emotion against the true one: Unknown when either is missing or not one of the
// model's emotions; NearMiss when both are on the affect grid and neighbours (Chebyshev distance
// 1, the paper's near misses).
Verdict emotionVerdict(const LiveModel& model, int decided, int truth);
// The decided gesture against the true one: Unknown when either is missing or not one of the
// model's gestures.
Verdict gestureVerdict(const LiveModel& model, int decided, int truth);

// The decisions against the true labels, over every touch (not only the recent ones).
struct LiveScore {
  int decisions = 0;      // final decisions
  int emotionScored = 0;  // ... with a known true emotion
  int emotionRight = 0, emotionNearMiss = 0;
  int gestureScored = 0, gestureRight = 0;

  void add(Verdict emotion, Verdict gesture);
  double emotionAccuracy() const;  // right / scored; NaN when none was scored
  double gestureAccuracy() const;
};

}  // namespace ta
