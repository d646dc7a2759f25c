// The live stream protocol: round trips, chunking, and every kind of bad input is counted, never
// delivered and never a crash.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "core/live/stream_protocol.hpp"

namespace ta {
namespace {

Frame sampleFrame(uint32_t seq, int channels = 56, bool accel = true) {
  Frame f;
  f.sequence = seq;
  f.timestampUs = 20000ull * seq + 7;
  for (int c = 0; c < channels; ++c)
    f.pressure.push_back(float((c * 37 + seq * 11) % 1024));
  if (accel) f.accel = {0.01f * float(seq), -0.98f, 0.125f};
  return f;
}

void expectSame(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.timestampUs, b.timestampUs);
  EXPECT_EQ(a.pressure, b.pressure);
  EXPECT_EQ(a.accel, b.accel);
  EXPECT_EQ(a.truth, b.truth);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
}

TEST(BinaryFrame, LayoutIsAsDocumented) {
  Frame f = sampleFrame(5, 2, true);
  const auto bytes = encodeFrame(f);
  ASSERT_EQ(bytes.size(), 24u + 4 * 5 + 4);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "TAF1");
  EXPECT_EQ(bytes[4] | (bytes[5] << 8), int(bytes.size()));
  EXPECT_EQ(bytes[6], 1);  // Samples
  EXPECT_EQ(bytes[8], 5);  // sequence, little-endian
  EXPECT_EQ(bytes[20], 2);
  EXPECT_EQ(bytes[22], 3);
}

TEST(BinaryFrame, RoundTripsInAnyChunking) {
  std::vector<uint8_t> stream;
  std::vector<Frame> sent;
  for (uint32_t s = 0; s < 50; ++s) {
    sent.push_back(sampleFrame(s));
    if (s == 0) sent.back().flags = kFrameFlagRestart;
    encodeFrame(sent.back(), stream);
  }
  Frame end;
  end.type = FrameType::EndOfStream;
  end.sequence = 50;
  sent.push_back(end);
  encodeFrame(end, stream);
  for (size_t chunk : {size_t(1), size_t(3), size_t(7), size_t(100), stream.size()}) {
    FrameDecoder d;
    std::vector<Frame> got;
    for (size_t i = 0; i < stream.size(); i += chunk)
      d.feed({stream.data() + i, std::min(chunk, stream.size() - i)}, got);
    d.endOfStream();
    ASSERT_EQ(got.size(), sent.size()) << "chunk " << chunk;
    for (size_t i = 0; i < sent.size(); ++i)
      expectSame(got[i], sent[i]);
    EXPECT_EQ(d.stats().problems(), 0u);
    EXPECT_EQ(d.stats().garbageBytes, 0u);
    EXPECT_EQ(d.buffered(), 0u);
  }
}

TEST(BinaryFrame, BadCrcIsMalformedAndTheNextFrameStillDecodes) {
  std::vector<uint8_t> stream;
  encodeFrame(sampleFrame(0), stream);
  const size_t second = stream.size();
  encodeFrame(sampleFrame(1), stream);
  encodeFrame(sampleFrame(2), stream);
  stream[second + 30] ^= 0x40;  // flip a payload bit of frame 1
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  d.endOfStream();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].sequence, 0u);
  EXPECT_EQ(got[1].sequence, 2u);
  EXPECT_EQ(d.stats().malformed, 1u);
  EXPECT_EQ(d.stats().missing, 1u);  // frame 1 never arrived intact
}

TEST(BinaryFrame, GarbageBetweenFramesIsSkipped) {
  std::vector<uint8_t> stream = {'x', 'T', 'A', 0, 'T', 'A', 'F'};
  encodeFrame(sampleFrame(0), stream);
  for (int i = 0; i < 100; ++i)
    stream.push_back(uint8_t(i * 7));
  encodeFrame(sampleFrame(1), stream);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  d.endOfStream();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(d.stats().malformed, 2u);  // two runs of garbage
  EXPECT_EQ(d.stats().garbageBytes, 107u);
}

TEST(BinaryFrame, CorruptLengthDoesNotSwallowFollowingFrames) {
  std::vector<uint8_t> stream;
  encodeFrame(sampleFrame(0), stream);
  stream[4] = 0xFF;  // frameBytes no longer matches the counts
  stream[5] = 0x7F;
  encodeFrame(sampleFrame(1), stream);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence, 1u);
  EXPECT_EQ(d.stats().malformed, 1u);
}

TEST(BinaryFrame, TruncatedAtEndOfStream) {
  auto bytes = encodeFrame(sampleFrame(0));
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed({bytes.data(), bytes.size() - 5}, got);
  EXPECT_TRUE(got.empty());
  d.endOfStream();
  EXPECT_EQ(d.stats().truncated, 1u);
  EXPECT_EQ(d.buffered(), 0u);
}

TEST(BinaryFrame, DatagramsNeverJoin) {
  auto a = encodeFrame(sampleFrame(0));
  auto b = encodeFrame(sampleFrame(1));
  FrameDecoder d;
  std::vector<Frame> got;
  d.feedDatagram({a.data(), a.size() - 10}, got);  // cut datagram
  d.feedDatagram(b, got);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence, 1u);
  EXPECT_EQ(d.stats().truncated, 1u);
  EXPECT_EQ(d.stats().malformed, 0u);
}

TEST(BinaryFrame, NonFiniteValuesAreRejectedEvenWithAGoodCrc) {
  Frame f = sampleFrame(0);
  f.pressure[3] = std::numeric_limits<float>::quiet_NaN();
  auto bytes = encodeFrame(f);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(bytes, got);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(d.stats().malformed, 1u);
}

TEST(BinaryFrame, UnknownTypeAndTooManyAccelValuesAreMalformed) {
  auto bytes = encodeFrame(sampleFrame(0));
  bytes[6] = 9;
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(bytes, got);
  d.endOfStream();
  EXPECT_TRUE(got.empty());
  EXPECT_GE(d.stats().malformed, 1u);
  Frame f = sampleFrame(0);
  f.accel.push_back(1);
  EXPECT_THROW(encodeFrame(f), std::invalid_argument);
}

TEST(Sequence, OutOfOrderDuplicatesAndGapsAreCounted) {
  std::vector<uint8_t> stream;
  for (uint32_t s : {0u, 1u, 2u, 5u, 3u, 5u, 6u, 10u})
    encodeFrame(sampleFrame(s), stream);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  std::vector<uint32_t> seqs;
  for (auto& f : got)
    seqs.push_back(f.sequence);
  EXPECT_EQ(seqs, (std::vector<uint32_t>{0, 1, 2, 5, 6, 10}));
  EXPECT_EQ(d.stats().outOfOrder, 2u);  // 3 (late) and 5 (duplicate)
  EXPECT_EQ(d.stats().missing, 2u + 3u);
  EXPECT_EQ(d.stats().frames, 6u);
}

TEST(Sequence, WrapsAroundAndRestarts) {
  std::vector<uint8_t> stream;
  encodeFrame(sampleFrame(0xFFFFFFFEu), stream);
  encodeFrame(sampleFrame(0xFFFFFFFFu), stream);
  encodeFrame(sampleFrame(0), stream);
  Frame restart = sampleFrame(0);
  restart.flags = kFrameFlagRestart;
  encodeFrame(restart, stream);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  EXPECT_EQ(got.size(), 4u);
  EXPECT_EQ(d.stats().problems(), 0u);
}

TEST(Sequence, LayoutChangeIsDroppedUntilRestart) {
  std::vector<uint8_t> stream;
  encodeFrame(sampleFrame(0, 56), stream);
  encodeFrame(sampleFrame(1, 10), stream);
  Frame r = sampleFrame(2, 10);
  r.flags = kFrameFlagRestart;
  encodeFrame(r, stream);
  encodeFrame(sampleFrame(3, 10), stream);
  FrameDecoder d;
  std::vector<Frame> got;
  d.feed(stream, got);
  EXPECT_EQ(got.size(), 3u);
  EXPECT_EQ(d.stats().layoutChanges, 1u);
}

TEST(BinaryFrame, RandomBytesNeverCrashAndNeverDeliverGarbage) {
  std::mt19937 rng(42);
  std::vector<uint8_t> good;
  for (uint32_t s = 0; s < 200; ++s)
    encodeFrame(sampleFrame(s), good);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<uint8_t> bytes = good;
    // Corrupt a few random bytes, drop some ranges, insert random bytes.
    for (int k = 0; k < 20; ++k)
      bytes[rng() % bytes.size()] = uint8_t(rng());
    for (int k = 0; k < 5; ++k) {
      size_t at = rng() % bytes.size();
      bytes.erase(bytes.begin() + at, bytes.begin() + std::min(bytes.size(), at + rng() % 300));
      std::vector<uint8_t> junk(rng() % 100);
      for (auto& j : junk)
        j = uint8_t(rng());
      at = rng() % bytes.size();
      bytes.insert(bytes.begin() + at, junk.begin(), junk.end());
    }
    FrameDecoder d;
    std::vector<Frame> got;
    for (size_t i = 0; i < bytes.size();) {
      const size_t n = std::min(bytes.size() - i, size_t(1 + rng() % 500));
      d.feed({bytes.data() + i, n}, got);
      i += n;
    }
    d.endOfStream();
    EXPECT_GT(d.stats().problems(), 0u);
    EXPECT_LT(got.size(), 200u);
    // Every delivered frame is one that was sent, bit for bit.
    for (const Frame& f : got) {
      ASSERT_LT(f.sequence, 200u);
      expectSame(f, sampleFrame(f.sequence));
    }
  }
}

TEST(TextFrame, RoundTripsExactly) {
  Frame f = sampleFrame(3);
  f.pressure[0] = 0.1f;
  f.accel[1] = -1.0f / 3.0f;
  f.flags = kFrameFlagRestart;
  const std::string line = encodeFrameText(f);
  EXPECT_EQ(line.substr(0, 9), "F! 3 6000");
  Frame g;
  ASSERT_TRUE(parseFrameText(line.substr(0, line.size() - 1), g));
  expectSame(f, g);
  Frame e;
  e.type = FrameType::EndOfStream;
  e.sequence = 4;
  e.timestampUs = 99;
  EXPECT_EQ(encodeFrameText(e), "E 4 99\n");
}

TEST(TextFrame, DecoderHandlesChunksCommentsCrlfAndBadLines) {
  std::string text = "# a comment\n\n" + encodeFrameText(sampleFrame(0, 2, false));
  text += "F 1 20000 2 3 1 2 0 0\r\n";  // one accel value short: malformed
  text += "F 2 40000 2 0 1 2 3\n";      // one value too many: malformed
  text += "F 3 60000 2 0 1 nan\n";      // NaN: malformed
  text += "hello\n";                    // not a frame
  text += "F 4 80000 2 0 10.5 20\r\n";  // good (CRLF)
  text += "F 5 100000 2 0 1";           // cut off at the end
  TextFrameDecoder d;
  std::vector<Frame> got;
  for (size_t i = 0; i < text.size(); i += 5)
    d.feed(std::string_view(text).substr(i, 5), got);
  d.endOfStream(got);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].sequence, 4u);
  EXPECT_EQ(got[1].pressure, (std::vector<float>{10.5f, 20.0f}));
  EXPECT_EQ(d.stats().malformed, 4u);
  EXPECT_EQ(d.stats().truncated, 1u);
  EXPECT_EQ(d.stats().missing, 3u);  // 1, 2, 3 never delivered
}

TEST(TextFrame, OverlongLineIsSkipped) {
  TextFrameDecoder d;
  std::vector<Frame> got;
  std::string junk(TextFrameDecoder::kMaxTextLine + 10, '1');
  d.feed(junk, got);
  d.feed("1111\n", got);
  d.feed(encodeFrameText(sampleFrame(0, 3)), got);
  d.endOfStream(got);
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(d.stats().malformed, 1u);
}

// The optional true labels (docs/live.md "True labels"): 8 bytes before the CRC, flag bit 1.
TEST(FrameTruth, BinaryLayoutIsAsDocumentedAndRoundTrips) {
  Frame f = sampleFrame(5, 2, true);
  f.truth = FrameTruth{1234, 7, 25};
  const auto bytes = encodeFrame(f);
  ASSERT_EQ(bytes.size(), 24u + 4 * 5 + 8 + 4);
  EXPECT_EQ(bytes[4] | (bytes[5] << 8), int(bytes.size()));
  EXPECT_EQ(bytes[7], kFrameFlagTruth);
  const size_t at = 24 + 4 * 5;
  EXPECT_EQ(bytes[at] | (bytes[at + 1] << 8), 1234);  // trial, i32 little-endian
  EXPECT_EQ(bytes[at + 4], 7);                        // emotion, i16
  EXPECT_EQ(bytes[at + 6], 25);                       // gesture, i16
  // -1 (none) both ways, in any chunking, beside unlabelled frames of the same stream.
  Frame rest = sampleFrame(6, 2, true);
  Frame none = sampleFrame(7, 2, true);
  none.truth = FrameTruth{8, -1, -1};
  std::vector<uint8_t> stream;
  for (const Frame* x : {&f, &rest, &none})
    encodeFrame(*x, stream);
  for (size_t chunk : {size_t(1), size_t(5), stream.size()}) {
    FrameDecoder d;
    std::vector<Frame> got;
    for (size_t i = 0; i < stream.size(); i += chunk)
      d.feed({stream.data() + i, std::min(chunk, stream.size() - i)}, got);
    ASSERT_EQ(got.size(), 3u) << "chunk " << chunk;
    expectSame(got[0], f);
    expectSame(got[1], rest);
    expectSame(got[2], none);
    EXPECT_EQ(got[0].flags, 0);  // the truth bit is in Frame::truth, not in flags
    EXPECT_EQ(d.stats().problems(), 0u);
  }
}

TEST(FrameTruth, OldFramesWithoutLabelsStillDecode) {
  // A 2-channel frame as a sender without labels writes it (no flag, no field), byte by byte.
  std::vector<uint8_t> old = {'T', 'A', 'F', '1', 36, 0, 1, kFrameFlagRestart, 9, 0, 0, 0};
  for (int i = 0; i < 8; ++i)
    old.push_back(i == 0 ? 100 : 0);  // timestamp 100 us
  old.insert(old.end(), {2, 0, 0, 0});
  for (float v : {12.0f, 0.5f})
    for (int i = 0; i < 4; ++i)
      old.push_back(uint8_t(std::bit_cast<uint32_t>(v) >> (8 * i)));
  const uint32_t crc = crc32(old);
  for (int i = 0; i < 4; ++i)
    old.push_back(uint8_t(crc >> (8 * i)));
  FrameDecoder d;
  std::vector<Frame> got;
  d.feedDatagram(old, got);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].pressure, (std::vector<float>{12.0f, 0.5f}));
  EXPECT_FALSE(got[0].truth.has_value());
  EXPECT_EQ(encodeFrame(got[0]), old);  // and the encoder writes the same bytes
  Frame text;
  ASSERT_TRUE(parseFrameText("F 3 60000 2 0 12 0.5", text));
  EXPECT_FALSE(text.truth.has_value());
}

TEST(FrameTruth, BadLabelsAreMalformedNeverDelivered) {
  Frame f = sampleFrame(0, 2, false);
  f.truth = FrameTruth{3, -2, 0};  // below -1: no such label
  FrameDecoder d;
  std::vector<Frame> got;
  d.feedDatagram(encodeFrame(f), got);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(d.stats().malformed, 1u);
  // The flag without the 8 bytes: the length disagrees with the counts.
  std::vector<uint8_t> bytes = encodeFrame(sampleFrame(1, 2, false));
  bytes[7] |= kFrameFlagTruth;
  FrameDecoder d2;
  d2.feedDatagram(bytes, got);
  EXPECT_TRUE(got.empty());
  EXPECT_GE(d2.stats().malformed, 1u);
  // Text: the marker needs exactly three integers, each -1 or above.
  Frame t;
  EXPECT_FALSE(parseFrameText("F 3 60000 2 0 12 0.5 T 1 2", t));
  EXPECT_FALSE(parseFrameText("F 3 60000 2 0 12 0.5 T 1 2 x", t));
  EXPECT_FALSE(parseFrameText("F 3 60000 2 0 12 0.5 T 1 -3 0", t));
  EXPECT_FALSE(parseFrameText("F 3 60000 2 0 12 0.5 T 1 2 3 4", t));
  ASSERT_TRUE(parseFrameText("F 3 60000 2 0 12 0.5 T 11 -1 4", t));
  EXPECT_EQ(t.truth, (FrameTruth{11, -1, 4}));
}

TEST(FrameTruth, TextRoundTrips) {
  Frame f = sampleFrame(4, 3, true);
  f.truth = FrameTruth{42, 3, 17};
  const std::string line = encodeFrameText(f);
  EXPECT_NE(line.find(" T 42 3 17\n"), std::string::npos) << line;
  TextFrameDecoder d;
  std::vector<Frame> got;
  d.feed(line, got);
  ASSERT_EQ(got.size(), 1u);
  expectSame(got[0], f);
}

}  // namespace
}  // namespace ta
