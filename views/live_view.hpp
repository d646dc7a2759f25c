#pragma once
// The Live view (docs/live.md): the FSR map showing the incoming frames, the decided emotion on the
// affect grid with its near-miss neighbourhood, emotion and gesture probability bars, the
// probability history of the current touch, recent decisions, stream health and latency, and the
// "how early can it tell?" chart. Draws only from an immutable LiveSnapshot.
#include <memory>
#include <string>
#include <vector>

#include "core/live/recognizer.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/live/truth.hpp"

namespace ta::views {

// Published by app/live/session (worker thread); never mutated once published.
struct LiveSnapshot {
  std::shared_ptr<const LiveModel> model;
  LiveEstimate estimate;
  std::vector<float> pressure, accel;              // the last frame
  std::vector<std::vector<float>> emotionHistory;  // direct emotion probabilities, oldest first
  StreamStats stream;
  uint64_t mismatchedFrames = 0;
  double latencyP50 = 0, latencyP99 = 0;  // microseconds over the session (NaN before any)
  std::string source;                     // the listening address
  std::string status;                     // "listening on ...", "stopped", an error
  // The stream ended (its end-of-stream frame arrived, or the session was stopped) and no frame
  // has arrived since: the last touch is decided, nothing is updating.
  bool ended = false;
  uint64_t endOfStreamFrames = 0;  // received (counted in stream.frames, not in estimate.frames)
  struct Decision {
    int touch = 0;
    int emotion = -1, gesture = -1;
    float probability = 0;
    double seconds = 0;
    std::optional<FrameTruth> truth;  // the stream's true labels for the touch, when it has them
    // The decision of a final estimate (estimate.final && estimate.valid).
    static Decision of(const LiveEstimate& e);
  };
  std::vector<Decision> decisions;  // finished touches, most recent last (the last kMaxDecisions)
  static constexpr size_t kMaxDecisions = 5000;
  LiveScore score;  // every decision so far against the true labels
  // Keeps `d` (dropping the oldest beyond kMaxDecisions) and scores it.
  void addDecision(const Decision& d);
};

class LiveView {
 public:
  // `early` (optional) is drawn as the accuracy-vs-fraction-seen chart.
  void draw(const LiveSnapshot* snapshot, const EarlyRecognitionResult* early, float scale);
};

}  // namespace ta::views
