#pragma once
// The receive -> recognise loop shared by `touchaffect live` (on the main thread) and the GUI's
// Live mode (LiveSession runs it on a worker thread and publishes immutable snapshots).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/live/recognizer.hpp"
#include "io/stream_transport.hpp"
#include "views/live_view.hpp"

namespace ta::app {

struct LiveLoopOptions {
  double durationSeconds = 0;  // stop after this long; 0 = no limit
  double idleExitSeconds = 0;  // stop when nothing arrived for this long (from the start, or
                               // from the last frame); 0 = never
  bool stopAtEndOfStream = true;
  int pollMs = 20;
  // Called after a poll that brought no frame (the stream paused or ended): a caller that
  // throttles its updates publishes what it held back.
  std::function<void()> onIdle;
  // Called when an end-of-stream frame arrives, before the open touch is decided.
  std::function<void()> onEndOfStream;
};

// Latency of each probability update: frame arrival (bytes read) -> probabilities updated.
struct LatencyStats {
  std::vector<float> microseconds;
  double percentile(double p) const;  // p in [0, 100]; NaN when empty
};

struct LiveLoopResult {
  StreamStats stream;
  uint64_t framesProcessed = 0;
  uint64_t updates = 0;
  int touches = 0;
  uint64_t mismatchedFrames = 0;
  double seconds = 0;  // wall clock from the first frame to the end
  bool endOfStream = false;
  LatencyStats latency;
};

// Called after every frame; `updated` when the probabilities were recomputed (estimate().final
// marks a touch's end), with that update's latency (arrival -> updated), else latency < 0.
using LiveUpdateCallback =
    std::function<void(const LiveRecognizer&, bool updated, double latencyMicroseconds)>;

// Runs until `stop` is set, the stream ends (EndOfStream frame / stdin EOF) or a limit is hit.
// A touch open when the stream ends (or at an EndOfStream frame the loop keeps listening past)
// is decided then, as if its offset had followed: no counted touch goes undecided.
LiveLoopResult runLiveLoop(io::FrameReceiver& receiver, LiveRecognizer& recognizer,
                           const LiveLoopOptions& options, const LiveUpdateCallback& onUpdate,
                           const std::atomic<bool>& stop);

using LiveSnapshot = views::LiveSnapshot;

// A live session on a worker thread (the GUI's Live mode).
class LiveSession {
 public:
  LiveSession(std::shared_ptr<const LiveModel> model, const std::string& address,
              LiveOptions options = {});
  ~LiveSession();  // stops and joins
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  std::shared_ptr<const LiveSnapshot> snapshot() const;
  void stop();
  uint16_t port() const { return port_; }
  // Called (from the worker) whenever a new snapshot is published, e.g. glfwPostEmptyEvent.
  void setOnPublish(std::function<void()> f);

 private:
  void publish(const LiveRecognizer& r, bool updated, const std::string& status);

  std::shared_ptr<const LiveModel> model_;
  std::unique_ptr<io::FrameReceiver> receiver_;
  LiveOptions options_;
  std::string address_;
  uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::shared_ptr<const LiveSnapshot> snapshot_;
  std::function<void()> onPublish_;
  std::vector<std::vector<float>> history_;
  LiveSnapshot record_;  // the decisions so far and their score (only those two are used)
  std::vector<float> latencies_;
  std::chrono::steady_clock::time_point lastPublish_{};
  bool heldBack_ = false;
  uint64_t endsSeen_ = 0;              // end-of-stream frames received
  uint64_t framesAtEnd_ = UINT64_MAX;  // recognised frames when the last one arrived  // frames
                                       // arrived since the last published snapshot (throttle)
  std::thread worker_;
};

}  // namespace ta::app
