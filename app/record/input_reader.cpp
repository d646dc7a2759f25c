#include "app/record/input_reader.hpp"

#include <chrono>

namespace ta::app {

InputReader::InputReader(std::unique_ptr<io::FrameReceiver> receiver)
    : receiver_(std::move(receiver)), describe_(receiver_->describe()) {
  thread_ = std::thread([this] { loop(); });
}

InputReader::~InputReader() {
  stop_.store(true);
  thread_.join();
}

void InputReader::loop() {
  std::vector<io::ReceivedFrame> frames;
  try {
    while (!stop_.load()) {
      frames.clear();
      receiver_->receive(frames, 20);
      const StreamStats stats = receiver_->stats();
      const bool connected = receiver_->connected();
      std::lock_guard lock(mutex_);
      for (io::ReceivedFrame& f : frames) {
        if (queue_.size() < kMaxQueued)
          queue_.push_back(std::move(f));
        else
          ++overflowed_;
      }
      stats_ = stats;
      connected_ = connected;
      if (!frames.empty()) ready_.notify_one();
    }
  } catch (...) {
    std::lock_guard lock(mutex_);
    error_ = std::current_exception();
    ready_.notify_one();
  }
}

void InputReader::take(std::vector<io::ReceivedFrame>& out, int timeoutMs) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, std::chrono::milliseconds(timeoutMs),
                  [&] { return !queue_.empty() || error_; });
  if (error_) std::rethrow_exception(error_);
  if (out.empty()) {
    out.swap(queue_);
  } else {
    for (io::ReceivedFrame& f : queue_)
      out.push_back(std::move(f));
    queue_.clear();
  }
}

StreamStats InputReader::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

bool InputReader::connected() const {
  std::lock_guard lock(mutex_);
  return connected_;
}

uint64_t InputReader::overflowed() const {
  std::lock_guard lock(mutex_);
  return overflowed_;
}

}  // namespace ta::app
