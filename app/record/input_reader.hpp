#pragma once
// The recorder's frame input on a thread of its own: it reads the input continuously into memory,
// so the recording loop may take its time (committing a trial to the study file, announcing a
// prompt) without the port's or the socket's buffer filling behind it. Frames, the decoder's
// counts and the connection state are handed over under a lock.
#include <atomic>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/stream_transport.hpp"

namespace ta::app {

class InputReader {
 public:
  explicit InputReader(std::unique_ptr<io::FrameReceiver> receiver);
  ~InputReader();
  InputReader(const InputReader&) = delete;
  InputReader& operator=(const InputReader&) = delete;

  // Moves every frame read so far into `out`, waiting up to timeoutMs when there is none.
  // Rethrows what the reading thread failed with (a port that can no longer be polled).
  void take(std::vector<io::ReceivedFrame>& out, int timeoutMs);
  StreamStats stats() const;
  bool connected() const;
  std::string describe() const { return describe_; }
  // Frames dropped because the recording loop left more than kMaxQueued unread (never in
  // practice: minutes of frames at any sensor's rate).
  uint64_t overflowed() const;

  static constexpr size_t kMaxQueued = size_t(1) << 20;

 private:
  void loop();

  std::unique_ptr<io::FrameReceiver> receiver_;
  std::string describe_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<io::ReceivedFrame> queue_;
  StreamStats stats_;
  bool connected_ = true;
  uint64_t overflowed_ = 0;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace ta::app
