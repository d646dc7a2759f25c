#pragma once
// Transports for the live stream (docs/live.md): UDP and TCP on an IPv4 address (POSIX sockets),
// and stdin/stdout. Addresses:
//   udp://HOST:PORT   one binary frame per datagram
//   tcp://HOST:PORT   a byte stream of binary frames (the receiver listens, the sender connects)
//   stdio  or  -     text lines (receiver reads stdin, sender writes stdout)
//   serial://DEVICE?baud=N&format=auto|binary|text&accel=K   a serial port (io/serial_transport):
//                     binary frames, text frames or plain lines of values (docs/recording.md)
//   pty://LINK        (sender) a new pseudo-terminal, LINK a symlink to it: a virtual serial port
//   osc.udp://HOST:PORT  OSC over UDP, one message of floats per frame (io/osc_transport)
// HOST is a dotted IPv4 address or "localhost"; PORT 0 lets a receiver pick a free port (tests).
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/live/stream_protocol.hpp"

namespace ta::io {

struct StreamAddress {
  enum class Kind { Udp, Tcp, Stdio, Serial, Pty, Osc };
  Kind kind = Kind::Stdio;
  std::string host = "127.0.0.1";
  uint16_t port = 0;
  // Serial and pty: the device (or link) path, the line speed and the framing. Serial and OSC:
  // how many trailing values of a plain line / message are accelerometer (-1 = not said: the
  // recorder fills in its layout's 0 or 3).
  std::string device;
  int baud = 115200;
  enum class Format { Auto, Binary, Text };
  Format format = Format::Auto;
  int accelValues = -1;

  // Throws InputError(text, what was expected) for anything else.
  static StreamAddress parse(const std::string& text);
  std::string toString() const;
};

using SteadyTime = std::chrono::steady_clock::time_point;

struct ReceivedFrame {
  Frame frame;
  SteadyTime arrival;  // when the bytes carrying it were read (for latency measurement)
};

class FrameReceiver {
 public:
  virtual ~FrameReceiver() = default;
  // Opens the address for receiving (binds/listens). Throws std::runtime_error naming the
  // address when the socket cannot be set up (port in use, bad host).
  static std::unique_ptr<FrameReceiver> open(const StreamAddress& address);

  // Waits up to timeoutMs (0 = poll, < 0 = forever) for data, then appends every complete frame
  // that is available. Returns false once the source can deliver nothing more (stdin at EOF);
  // a TCP receiver goes back to listening when its client disconnects.
  virtual bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) = 0;

  virtual StreamStats stats() const = 0;
  virtual uint16_t port() const { return 0; }  // the bound port (UDP/TCP)
  virtual std::string describe() const = 0;
  virtual int connections() const { return 0; }  // TCP clients accepted so far
  // False while a device is gone (a serial port unplugged): the receiver reopens it by itself.
  virtual bool connected() const { return true; }
};

class FrameSender {
 public:
  virtual ~FrameSender() = default;
  // UDP: a connected datagram socket. TCP: connects, retrying until connectTimeout (so the
  // receiver may start a little later). Stdio: text to stdout. Throws std::runtime_error.
  static std::unique_ptr<FrameSender> open(
      const StreamAddress& address,
      std::chrono::milliseconds connectTimeout = std::chrono::milliseconds(5000));

  // Sends one frame. UDP drops are silent (the receiver counts them as missing); TCP blocks
  // while the receiver is slow. Throws std::runtime_error when the peer is gone (TCP, stdout).
  virtual void send(const Frame& frame) = 0;
  // Sends raw bytes as one datagram / stream chunk (tests inject malformed input with this).
  virtual void sendRaw(const std::vector<uint8_t>& bytes) = 0;
  virtual void flush() {}
};

// The local port of a bound socket (0 if it cannot be read).
uint16_t boundPort(int fd);

}  // namespace ta::io
