#pragma once
// The live stream protocol (docs/live.md): timestamped frames of pressure channels and
// accelerometer samples. Two encodings of the same Frame:
//  - binary, for UDP/TCP: a self-delimiting record with magic, length, sequence number, timestamp,
//    channel counts, float32 payload and a CRC-32, so a decoder can resynchronise after garbage;
//  - text, for stdin/stdout (serial bridges, microcontroller scripts): one line per frame.
// The decoders are incremental (feed any chunking of the bytes) and never throw on bad input: they
// count malformed, truncated, out-of-order and missing frames and go on.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ta {

enum class FrameType : uint8_t {
  Samples = 1,      // one time step of pressure (+ accelerometer) readings
  EndOfStream = 2,  // the sender is done; receivers may exit
};

// Frame flags (bit field).
inline constexpr uint8_t kFrameFlagRestart = 0x01;  // first frame of a (re)started sender: new seq
// The frame carries its true labels (an 8-byte field after the values). Set and cleared by the
// encoder from Frame::truth; a decoded Frame has it in `truth`, not in `flags`.
inline constexpr uint8_t kFrameFlagTruth = 0x02;

// The true labels of a frame, as a sender that knows them sends them (the virtual robot playing a
// study): indices into that study's trials, emotions and gestures, -1 where there is none (a
// gesture-only study has no emotion). The receiver's model must share the study's vocabularies
// for the indices to name the same classes (a model trained on that study does).
struct FrameTruth {
  int32_t trial = -1;
  int16_t emotion = -1;
  int16_t gesture = -1;
  bool operator==(const FrameTruth&) const = default;
};

struct Frame {
  FrameType type = FrameType::Samples;
  uint8_t flags = 0;
  uint32_t sequence = 0;     // +1 per frame; wraps modulo 2^32
  uint64_t timestampUs = 0;  // sender clock, microseconds (monotonic)
  std::vector<float> pressure;
  std::vector<float> accel;         // empty or 3 values (x, y, z in g)
  std::optional<FrameTruth> truth;  // Samples frames only; absent in unlabelled streams
};

// Binary layout, little-endian (see docs/live.md for the table).
inline constexpr uint8_t kFrameMagic[4] = {'T', 'A', 'F', '1'};
inline constexpr size_t kFrameHeaderBytes = 24;
inline constexpr size_t kFrameCrcBytes = 4;
inline constexpr size_t kFrameTruthBytes = 8;    // i32 trial, i16 emotion, i16 gesture
inline constexpr size_t kMaxFrameBytes = 65535;  // frameBytes is a u16
inline constexpr size_t kMaxFrameValues = (kMaxFrameBytes - kFrameHeaderBytes - kFrameCrcBytes) / 4;

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib's crc32.
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc = 0);

// Appends the binary encoding of `frame` to `out`. Throws std::invalid_argument when the frame has
// more values than fit in kMaxFrameBytes (a programming error, not bad input).
void encodeFrame(const Frame& frame, std::vector<uint8_t>& out);
std::vector<uint8_t> encodeFrame(const Frame& frame);

// The text encoding: "F <seq> <timestamp_us> <n_pressure> <n_accel> <v>... [T <trial> <emotion>
// <gesture>]" or "E <seq> <timestamp_us>" (end of stream), then '\n'. Restart flag: "F!" instead
// of "F".
std::string encodeFrameText(const Frame& frame);

// What the decoder has seen. `frames` counts frames delivered; the rest count problems.
struct StreamStats {
  uint64_t frames = 0;         // decoded and delivered (in order)
  uint64_t bytes = 0;          // bytes fed
  uint64_t malformed = 0;      // bad CRC, bad length, bad counts, unparsable text line
  uint64_t truncated = 0;      // a frame cut off by the end of a datagram, connection or stream
  uint64_t outOfOrder = 0;     // sequence number at or behind the newest seen: dropped
  uint64_t missing = 0;        // sequence numbers skipped over (gaps)
  uint64_t layoutChanges = 0;  // channel counts differ from the stream's first frame: dropped
  uint64_t garbageBytes = 0;   // bytes skipped while looking for the next frame

  uint64_t problems() const { return malformed + truncated + outOfOrder + missing + layoutChanges; }
};

// Sequence bookkeeping shared by both decoders: delivers frames whose sequence is ahead of the
// newest seen (counting gaps as missing), drops late/duplicate ones, and drops frames whose channel
// counts differ from the stream's first frame (a restart frame re-locks the layout).
class SequenceTracker {
 public:
  // True if the frame should be delivered; updates `stats`.
  bool accept(const Frame& frame, StreamStats& stats);
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  bool locked_ = false;  // layout known (from the first Samples frame)
  uint32_t newest_ = 0;
  size_t pressureCount_ = 0, accelCount_ = 0;
};

// Incremental binary decoder. For a byte stream (TCP, a pipe) call feed() with whatever arrived
// and endOfStream() when the connection closes; for UDP call feedDatagram() per datagram.
class FrameDecoder {
 public:
  // Appends decoded frames (in arrival order, late ones dropped) to `out`.
  void feed(std::span<const uint8_t> bytes, std::vector<Frame>& out);
  // One datagram = whole frames; leftover bytes count as truncated, never joined to the next one.
  void feedDatagram(std::span<const uint8_t> datagram, std::vector<Frame>& out);
  // The connection closed: a partial frame still buffered counts as truncated. The sequence state
  // is kept (a reconnecting sender continues, or restarts with kFrameFlagRestart).
  void endOfStream();

  const StreamStats& stats() const { return stats_; }
  size_t buffered() const { return buffer_.size() - start_; }

 private:
  void drain(std::vector<Frame>& out, bool final);

  std::vector<uint8_t> buffer_;
  size_t start_ = 0;        // first unconsumed byte in buffer_
  bool inGarbage_ = false;  // inside a run of skipped bytes (counted once as malformed)
  StreamStats stats_;
  SequenceTracker tracker_;
};

// Incremental text decoder: lines end with '\n' ("\r\n" accepted); blank lines and lines starting
// with '#' are ignored. Lines longer than kMaxTextLine are malformed (skipped to the next '\n').
class TextFrameDecoder {
 public:
  static constexpr size_t kMaxTextLine = 1 << 20;

  void feed(std::string_view text, std::vector<Frame>& out);
  // A last line without '\n' is parsed (delivered to `out`), counted truncated if it fails.
  void endOfStream(std::vector<Frame>& out);

  const StreamStats& stats() const { return stats_; }

 private:
  void parseLine(std::string_view line, std::vector<Frame>& out, bool last);

  std::string partial_;
  bool discarding_ = false;  // inside an over-long line
  StreamStats stats_;
  SequenceTracker tracker_;
};

// Parses one text line (without '\n'). Returns false (frame untouched) if it is not a valid frame.
bool parseFrameText(std::string_view line, Frame& frame);

}  // namespace ta
