#pragma once
// Fuzz targets for the live stream protocol (core/live/stream_protocol.hpp). The decoders must
// never throw, never hold more than one frame's worth of bytes, deliver frames in sequence order,
// and deliver frames that re-encode to a valid frame decoding to the same values.
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

#include "core/live/stream_protocol.hpp"
#include "tests/fuzz/common.hpp"

namespace ta::fuzz {

// Bitwise (NaN payloads included), and safe on empty vectors (memcmp on null is UB).
inline bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

inline bool sameFrame(const Frame& a, const Frame& b) {
  return a.type == b.type && a.sequence == b.sequence && a.timestampUs == b.timestampUs &&
         sameBits(a.pressure, b.pressure) && sameBits(a.accel, b.accel);
}

inline void checkDelivered(const std::vector<Frame>& frames, const StreamStats& stats) {
  TA_FUZZ_CHECK(stats.frames == frames.size());
  for (const Frame& f : frames) {
    TA_FUZZ_CHECK(f.accel.size() <= 3);
    TA_FUZZ_CHECK(f.pressure.size() + f.accel.size() <= kMaxFrameValues);
    // A delivered frame re-encodes and decodes to itself.
    FrameDecoder again;
    std::vector<Frame> back;
    again.feedDatagram(encodeFrame(f), back);
    TA_FUZZ_CHECK(back.size() == 1 && sameFrame(back[0], f));
  }
}

// Input: the first byte picks how the rest is cut into chunks (a TCP stream arrives in arbitrary
// pieces); the rest is fed as a byte stream, then the same bytes as one datagram.
inline void fuzzStreamBinary(std::string_view data) {
  if (data.empty()) return;
  const unsigned chunking = uint8_t(data[0]);
  data.remove_prefix(1);
  const auto* bytes = reinterpret_cast<const uint8_t*>(data.data());

  FrameDecoder stream;
  std::vector<Frame> frames;
  size_t pos = 0, step = 0;
  while (pos < data.size()) {
    const size_t len = std::min(
        data.size() - pos, chunking == 0 ? data.size() : size_t(1 + (chunking * (step + 7)) % 97));
    stream.feed(std::span(bytes + pos, len), frames);
    TA_FUZZ_CHECK(stream.buffered() <= kMaxFrameBytes + len);
    pos += len;
    ++step;
  }
  stream.endOfStream();
  TA_FUZZ_CHECK(stream.stats().bytes == data.size());
  checkDelivered(frames, stream.stats());

  // Chunking must not change what a stream decodes to.
  FrameDecoder whole;
  std::vector<Frame> wholeFrames;
  whole.feed(std::span(bytes, data.size()), wholeFrames);
  whole.endOfStream();
  TA_FUZZ_CHECK(wholeFrames.size() == frames.size());
  for (size_t i = 0; i < frames.size(); ++i)
    TA_FUZZ_CHECK(sameFrame(wholeFrames[i], frames[i]));

  FrameDecoder udp;
  std::vector<Frame> datagramFrames;
  udp.feedDatagram(std::span(bytes, data.size()), datagramFrames);
  TA_FUZZ_CHECK(udp.buffered() == 0);
  checkDelivered(datagramFrames, udp.stats());
}

// Text protocol: fed in chunks cut at the positions of '|' in the input (removed), then parsed
// line by line with parseFrameText; a frame parsed from text re-encodes to text that parses back.
inline void fuzzStreamText(std::string_view data) {
  TextFrameDecoder decoder;
  std::vector<Frame> frames;
  std::string whole;
  size_t start = 0;
  for (size_t i = 0; i <= data.size(); ++i) {
    if (i == data.size() || data[i] == '|') {
      const std::string_view piece = data.substr(start, i - start);
      whole.append(piece);
      decoder.feed(piece, frames);
      start = i + 1;
    }
  }
  decoder.endOfStream(frames);
  TA_FUZZ_CHECK(decoder.stats().frames == frames.size());

  size_t lineStart = 0;
  while (lineStart < whole.size()) {
    size_t end = whole.find('\n', lineStart);
    if (end == std::string::npos) end = whole.size();
    const std::string_view line(whole.data() + lineStart, end - lineStart);
    Frame f;
    if (parseFrameText(line, f)) {
      std::string text = encodeFrameText(f);
      TA_FUZZ_CHECK(!text.empty() && text.back() == '\n');
      text.pop_back();
      Frame g;
      TA_FUZZ_CHECK(parseFrameText(text, g));
      TA_FUZZ_CHECK(g.type == f.type && g.sequence == f.sequence &&
                    g.timestampUs == f.timestampUs && g.pressure.size() == f.pressure.size() &&
                    g.accel.size() == f.accel.size());
    }
    lineStart = end + 1;
  }
}

}  // namespace ta::fuzz
