#include "app/live/session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace ta::app {

double LatencyStats::percentile(double p) const {
  if (microseconds.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<float> v = microseconds;
  const size_t k =
      std::min(v.size() - 1, size_t(std::ceil(p / 100.0 * double(v.size()))) - (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

LiveLoopResult runLiveLoop(io::FrameReceiver& receiver, LiveRecognizer& recognizer,
                           const LiveLoopOptions& options, const LiveUpdateCallback& onUpdate,
                           const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  LiveLoopResult result;
  std::vector<io::ReceivedFrame> batch;
  const auto begin = Clock::now();
  Clock::time_point first{}, lastArrival{}, lastData = begin;
  bool started = false;
  int lastTouch = 0;
  const auto updated = [&](Clock::time_point arrival) {
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - arrival).count();
    ++result.updates;
    result.latency.microseconds.push_back(float(us));
    if (onUpdate) onUpdate(recognizer, true, us);
  };
  const auto finishTouch = [&](Clock::time_point arrival) {
    if (recognizer.finish()) updated(arrival);
  };
  while (!stop.load(std::memory_order_relaxed)) {
    batch.clear();
    const bool more = receiver.receive(batch, options.pollMs);
    if (!batch.empty())
      lastData = Clock::now();
    else if (options.onIdle)
      options.onIdle();
    for (io::ReceivedFrame& rf : batch) {
      if (!started) {
        started = true;
        first = rf.arrival;
      }
      lastArrival = rf.arrival;
      if (rf.frame.type == FrameType::EndOfStream) {
        result.endOfStream = true;
        if (options.onEndOfStream) options.onEndOfStream();
        finishTouch(rf.arrival);  // the sender's stream ended: so did its touch
        continue;
      }
      ++result.framesProcessed;
      if (recognizer.push(rf.frame))
        updated(rf.arrival);
      else if (onUpdate)
        onUpdate(recognizer, false, -1);
      lastTouch = recognizer.estimate().touchNumber;
    }
    const auto now = Clock::now();
    if (!more) break;
    if (result.endOfStream && options.stopAtEndOfStream) break;
    if (options.durationSeconds > 0 &&
        std::chrono::duration<double>(now - begin).count() >= options.durationSeconds)
      break;
    // Counted from the start until the first frame arrives, then from the last one.
    if (options.idleExitSeconds > 0 &&
        std::chrono::duration<double>(now - lastData).count() >= options.idleExitSeconds)
      break;
  }
  finishTouch(Clock::now());  // no frame follows: a touch still open is decided now
  result.touches = lastTouch;
  result.stream = receiver.stats();
  result.mismatchedFrames = recognizer.mismatchedFrames();
  result.seconds = started ? std::chrono::duration<double>(lastArrival - first).count() : 0;
  return result;
}

LiveSession::LiveSession(std::shared_ptr<const LiveModel> model, const std::string& address,
                         LiveOptions options)
    : model_(std::move(model)), options_(options), address_(address) {
  validateLiveOptions(options_);  // here, not on the worker, so the caller gets the error
  receiver_ = io::FrameReceiver::open(io::StreamAddress::parse(address));
  port_ = receiver_->port();
  auto first = std::make_shared<LiveSnapshot>();
  first->model = model_;
  record_.model = model_;
  first->source = receiver_->describe();
  first->status = "listening on " + first->source;
  snapshot_ = first;
  worker_ = std::thread([this] {
    LiveRecognizer recognizer(model_, options_);
    LiveLoopOptions loop;
    loop.stopAtEndOfStream = false;  // the GUI keeps listening for the next session
    std::string status = "listening on " + receiver_->describe();
    loop.onIdle = [&] {  // the last frames before a pause, which the throttle held back
      if (!heldBack_) return;
      lastPublish_ = {};
      publish(recognizer, false, status);
    };
    loop.onEndOfStream = [&] {
      ++endsSeen_;
      framesAtEnd_ = recognizer.estimate().frames;
    };
    try {
      runLiveLoop(
          *receiver_, recognizer, loop,
          [&](const LiveRecognizer& r, bool updated, double us) {
            if (updated) latencies_.push_back(float(us));
            publish(r, updated, status);
          },
          stop_);
      status = "stopped";
    } catch (const std::exception& e) {
      status = std::string("live stream failed: ") + e.what();
    }
    lastPublish_ = {};
    publish(recognizer, false, status);
  });
}

LiveSession::~LiveSession() {
  stop();
  if (worker_.joinable()) worker_.join();
}

void LiveSession::stop() {
  stop_.store(true);
}

void LiveSession::setOnPublish(std::function<void()> f) {
  std::lock_guard lock(mutex_);
  onPublish_ = std::move(f);
}

std::shared_ptr<const LiveSnapshot> LiveSession::snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

void LiveSession::publish(const LiveRecognizer& r, bool updated, const std::string& status) {
  const LiveEstimate& e = r.estimate();
  if (updated && e.valid && !e.final) {
    history_.push_back(e.emotionProbabilities);
    if (history_.size() > 500) history_.erase(history_.begin(), history_.begin() + 100);
  }
  if (updated && e.final && e.valid) record_.addDecision(LiveSnapshot::Decision::of(e));
  // At most ~60 snapshots a second (a final decision is always published).
  const auto now = std::chrono::steady_clock::now();
  if (!(updated && e.final) && now - lastPublish_ < std::chrono::milliseconds(16)) {
    heldBack_ = true;
    return;
  }
  lastPublish_ = now;
  heldBack_ = false;
  auto s = std::make_shared<LiveSnapshot>();
  s->model = model_;
  s->estimate = e;
  s->pressure = r.lastPressure();
  s->accel = r.lastAccel();
  s->emotionHistory = history_;
  s->stream = receiver_->stats();
  s->mismatchedFrames = r.mismatchedFrames();
  LatencyStats l{latencies_};
  s->latencyP50 = l.percentile(50);
  s->latencyP99 = l.percentile(99);
  if (latencies_.size() > 20000) latencies_.erase(latencies_.begin(), latencies_.begin() + 10000);
  s->source = receiver_->describe();
  s->status = status;
  s->decisions = record_.decisions;
  s->score = record_.score;
  s->endOfStreamFrames = endsSeen_;
  s->ended = e.frames == framesAtEnd_;
  std::function<void()> notify;
  {
    std::lock_guard lock(mutex_);
    snapshot_ = std::move(s);
    notify = onPublish_;
  }
  if (notify) notify();
}

}  // namespace ta::app
