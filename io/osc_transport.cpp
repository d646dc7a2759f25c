// OSC over UDP (docs/recording.md#osc), through liblo: the convention of Wekinator and GRT, one
// message per frame whose arguments are the frame's values (floats; ints and doubles accepted),
// the last `accel` of them the accelerometer. Any address pattern is a frame (/wek/inputs,
// /touchaffect/frame), except one ending in /end: the sender is done. OSC carries no sequence
// number, so frames are numbered as they arrive and stamped with their arrival time; an optional
// leading int32 argument in a message whose pattern ends in /frame is taken as the sequence
// number, and a following int64 (`h`) the sender's clock in microseconds (TouchAffect's own sender
// adds both, so gaps are counted and a touch is timed as it was sent).
#include <lo/lo.h>
#include <sys/socket.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/error.hpp"
#include "io/device_transports.hpp"

namespace ta::io {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kFramePath = "/touchaffect/frame";
constexpr const char* kEndPath = "/touchaffect/end";

bool endsWith(const char* s, const char* suffix) {
  const size_t n = std::strlen(s), m = std::strlen(suffix);
  return n >= m && std::strcmp(s + n - m, suffix) == 0;
}

class OscReceiver final : public FrameReceiver {
 public:
  explicit OscReceiver(const StreamAddress& a) : address_(a), start_(Clock::now()) {
    const std::string port = std::to_string(a.port);
    // No port: liblo picks a free one (tests).
    server_ =
        lo_server_new_with_proto(a.port ? port.c_str() : nullptr, LO_UDP, &OscReceiver::onError);
    if (!server_) throw std::runtime_error("cannot listen on " + a.toString() + " (port in use?)");
    lo_server_add_method(server_, nullptr, nullptr, &OscReceiver::onMessage, this);
    // A large kernel buffer rides out scheduling hiccups at high frame rates (as udp://).
    int size = 4 << 20;
    ::setsockopt(lo_server_get_socket_fd(server_), SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    port_ = uint16_t(lo_server_get_port(server_));
  }
  ~OscReceiver() override { lo_server_free(server_); }

  bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) override {
    out_ = &out;
    int wait = timeoutMs < 0 ? 1000 : timeoutMs;
    for (int k = 0; k < 64; ++k) {
      if (lo_server_recv_noblock(server_, wait) <= 0) break;
      wait = 0;
    }
    out_ = nullptr;
    return true;
  }
  StreamStats stats() const override { return stats_; }
  uint16_t port() const override { return port_; }
  std::string describe() const override {
    return "osc.udp://" + address_.host + ":" + std::to_string(port_);
  }

 private:
  static void onError(int, const char*, const char*) {}

  static int onMessage(const char* path, const char* types, lo_arg** argv, int argc,
                       lo_message message, void* self) {
    static_cast<OscReceiver*>(self)->take(path, types, argv, argc,
                                          lo_message_length(message, path));
    return 0;
  }

  // liblo hands out pointers into the message, where an argument is 4-byte aligned and the
  // lo_arg union needs 8: read each value by copying its bytes, never through the union.
  template <typename T>
  static T argument(const lo_arg* arg) {
    T v;
    std::memcpy(&v, static_cast<const void*>(arg), sizeof v);
    return v;
  }

  void take(const char* path, const char* types, lo_arg** argv, int argc, size_t bytes) {
    const auto arrival = Clock::now();
    stats_.bytes += bytes;
    Frame f;
    f.timestampUs =
        uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(arrival - start_).count());
    int first = 0;
    bool numbered = false;
    if (endsWith(path, "/end")) {
      f.type = FrameType::EndOfStream;
    } else {
      if (endsWith(path, "/frame") && argc > 0 && types[0] == 'i') {
        f.sequence = uint32_t(argument<int32_t>(argv[0]));
        numbered = true;
        first = 1;
        if (argc > 1 && types[1] == 'h') {  // the sender's clock, microseconds
          f.timestampUs = uint64_t(argument<int64_t>(argv[1]));
          first = 2;
        }
      }
      std::vector<float> values;
      for (int i = first; i < argc; ++i) {
        float v;
        if (types[i] == 'f')
          v = argument<float>(argv[i]);
        else if (types[i] == 'i')
          v = float(argument<int32_t>(argv[i]));
        else if (types[i] == 'd')
          v = float(argument<double>(argv[i]));
        else
          return void(++stats_.malformed);
        if (!std::isfinite(v)) return void(++stats_.malformed);
        values.push_back(v);
      }
      const int accel = std::max(address_.accelValues, 0);
      if (int(values.size()) <= accel) return void(++stats_.malformed);
      f.accel.assign(values.end() - accel, values.end());
      values.resize(values.size() - size_t(accel));
      f.pressure = std::move(values);
    }
    if (!numbered) f.sequence = next_;
    if (!started_) f.flags = kFrameFlagRestart;
    started_ = true;
    next_ = f.sequence + 1;
    if (!tracker_.accept(f, stats_)) return;
    ++stats_.frames;
    if (out_) out_->push_back({std::move(f), arrival});
  }

  StreamAddress address_;
  lo_server server_ = nullptr;
  uint16_t port_ = 0;
  std::vector<ReceivedFrame>* out_ = nullptr;
  StreamStats stats_;
  SequenceTracker tracker_;
  uint32_t next_ = 0;
  bool started_ = false;
  Clock::time_point start_;
};

class OscSender final : public FrameSender {
 public:
  explicit OscSender(const StreamAddress& a) : address_(a) {
    const std::string port = std::to_string(a.port);
    const std::string host = a.host == "localhost" ? "127.0.0.1" : a.host;
    target_ = lo_address_new(host.c_str(), port.c_str());
    if (!target_) throw std::runtime_error("cannot address " + a.toString());
  }
  ~OscSender() override { lo_address_free(target_); }

  void send(const Frame& frame) override {
    lo_message m = lo_message_new();
    if (frame.type == FrameType::EndOfStream) {
      lo_send_message(target_, kEndPath, m);
    } else {
      lo_message_add_int32(m, int32_t(frame.sequence));
      lo_message_add_int64(m, int64_t(frame.timestampUs));
      for (float v : frame.pressure)
        lo_message_add_float(m, v);
      for (float v : frame.accel)
        lo_message_add_float(m, v);
      lo_send_message(target_, kFramePath, m);  // UDP: a lost datagram is the receiver's gap
    }
    lo_message_free(m);
  }
  void sendRaw(const std::vector<uint8_t>& bytes) override {
    // Raw bytes as one datagram, through a plain OSC blob-less path: tests of malformed input.
    lo_message m = lo_message_new();
    lo_message_add_string(m, std::string(bytes.begin(), bytes.end()).c_str());
    lo_send_message(target_, kFramePath, m);
    lo_message_free(m);
  }

 private:
  StreamAddress address_;
  lo_address target_ = nullptr;
};

}  // namespace

std::unique_ptr<FrameReceiver> openOscReceiver(const StreamAddress& address) {
  return std::make_unique<OscReceiver>(address);
}

std::unique_ptr<FrameSender> openOscSender(const StreamAddress& address) {
  return std::make_unique<OscSender>(address);
}

}  // namespace ta::io
