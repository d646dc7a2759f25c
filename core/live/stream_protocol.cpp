#include "core/live/stream_protocol.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ta {

namespace {

constexpr uint8_t kMaxAccelValues = 3;

const std::array<uint32_t, 256>& crcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k)
        c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

void put16(uint8_t* p, uint16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = uint8_t(v >> (8 * i));
}
void put64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i)
    p[i] = uint8_t(v >> (8 * i));
}
uint16_t get16(const uint8_t* p) {
  return uint16_t(p[0] | (p[1] << 8));
}
uint32_t get32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}
uint64_t get64(const uint8_t* p) {
  return uint64_t(get32(p)) | (uint64_t(get32(p + 4)) << 32);
}

bool knownType(uint8_t t) {
  return t == uint8_t(FrameType::Samples) || t == uint8_t(FrameType::EndOfStream);
}

// Header fields consistent with each other? (Checked before waiting for the rest of a frame, so a
// corrupted length cannot make the decoder wait for bytes that never come.)
bool plausibleHeader(const uint8_t* p, size_t& frameBytes) {
  frameBytes = get16(p + 4);
  const uint8_t type = p[6];
  const bool truth = p[7] & kFrameFlagTruth;
  const size_t np = get16(p + 20), na = get16(p + 22);
  if (!knownType(type) || na > kMaxAccelValues) return false;
  if (type == uint8_t(FrameType::EndOfStream) && (np + na != 0 || truth)) return false;
  return frameBytes ==
         kFrameHeaderBytes + 4 * (np + na) + (truth ? kFrameTruthBytes : 0) + kFrameCrcBytes;
}

// A truth field names no trial, emotion or gesture below -1 (-1 = none).
bool validTruth(const FrameTruth& t) {
  return t.trial >= -1 && t.emotion >= -1 && t.gesture >= -1;
}

bool startsWithMagic(const uint8_t* p, size_t avail) {
  const size_t n = std::min<size_t>(avail, 4);
  return std::memcmp(p, kFrameMagic, n) == 0;
}

}  // namespace

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc) {
  const auto& t = crcTable();
  crc = ~crc;
  for (uint8_t b : bytes)
    crc = t[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void encodeFrame(const Frame& frame, std::vector<uint8_t>& out) {
  const size_t np = frame.pressure.size(), na = frame.accel.size();
  const bool truth = frame.truth.has_value() && frame.type == FrameType::Samples;
  const size_t bytes =
      kFrameHeaderBytes + 4 * (np + na) + (truth ? kFrameTruthBytes : 0) + kFrameCrcBytes;
  if (bytes > kMaxFrameBytes || na > kMaxAccelValues)
    throw std::invalid_argument("encodeFrame: too many values for one frame");
  const size_t base = out.size();
  out.resize(base + bytes);
  uint8_t* p = out.data() + base;
  std::memcpy(p, kFrameMagic, 4);
  put16(p + 4, uint16_t(bytes));
  p[6] = uint8_t(frame.type);
  p[7] = uint8_t((frame.flags & ~kFrameFlagTruth) | (truth ? kFrameFlagTruth : 0));
  put32(p + 8, frame.sequence);
  put64(p + 12, frame.timestampUs);
  put16(p + 20, uint16_t(np));
  put16(p + 22, uint16_t(na));
  uint8_t* v = p + kFrameHeaderBytes;
  for (float f : frame.pressure)
    put32(v, std::bit_cast<uint32_t>(f)), v += 4;
  for (float f : frame.accel)
    put32(v, std::bit_cast<uint32_t>(f)), v += 4;
  if (truth) {
    put32(v, uint32_t(frame.truth->trial));
    put16(v + 4, uint16_t(frame.truth->emotion));
    put16(v + 6, uint16_t(frame.truth->gesture));
    v += kFrameTruthBytes;
  }
  put32(v, crc32({p, bytes - kFrameCrcBytes}));
}

std::vector<uint8_t> encodeFrame(const Frame& frame) {
  std::vector<uint8_t> out;
  encodeFrame(frame, out);
  return out;
}

std::string encodeFrameText(const Frame& frame) {
  std::string s;
  s.reserve(24 + 10 * (frame.pressure.size() + frame.accel.size()));
  const bool restart = frame.flags & kFrameFlagRestart;
  s += frame.type == FrameType::EndOfStream ? "E" : "F";
  if (restart) s += '!';
  s += ' ';
  s += std::to_string(frame.sequence);
  s += ' ';
  s += std::to_string(frame.timestampUs);
  if (frame.type == FrameType::Samples) {
    s += ' ';
    s += std::to_string(frame.pressure.size());
    s += ' ';
    s += std::to_string(frame.accel.size());
    char buf[32];
    auto add = [&](float f) {
      // Shortest representation that round-trips exactly.
      auto r = std::to_chars(buf, buf + sizeof buf, f);
      s += ' ';
      s.append(buf, r.ptr);
    };
    for (float f : frame.pressure)
      add(f);
    for (float f : frame.accel)
      add(f);
    if (frame.truth)
      s += " T " + std::to_string(frame.truth->trial) + ' ' + std::to_string(frame.truth->emotion) +
           ' ' + std::to_string(frame.truth->gesture);
  }
  s += '\n';
  return s;
}

bool SequenceTracker::accept(const Frame& frame, StreamStats& stats) {
  const bool samples = frame.type == FrameType::Samples;
  if (!started_ || (frame.flags & kFrameFlagRestart)) {
    started_ = true;
    newest_ = frame.sequence;
    if (samples) {
      pressureCount_ = frame.pressure.size();
      accelCount_ = frame.accel.size();
      locked_ = true;
    } else {
      locked_ = false;
    }
    return true;
  }
  // Serial-number arithmetic: correct across the 2^32 wrap.
  const int32_t ahead = int32_t(frame.sequence - newest_);
  if (ahead <= 0) {
    ++stats.outOfOrder;
    return false;
  }
  stats.missing += uint64_t(ahead - 1);
  newest_ = frame.sequence;
  if (samples) {
    if (!locked_) {
      pressureCount_ = frame.pressure.size();
      accelCount_ = frame.accel.size();
      locked_ = true;
    } else if (frame.pressure.size() != pressureCount_ || frame.accel.size() != accelCount_) {
      ++stats.layoutChanges;
      return false;
    }
  }
  return true;
}

void FrameDecoder::feed(std::span<const uint8_t> bytes, std::vector<Frame>& out) {
  stats_.bytes += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  drain(out, false);
}

void FrameDecoder::feedDatagram(std::span<const uint8_t> datagram, std::vector<Frame>& out) {
  stats_.bytes += datagram.size();
  buffer_.insert(buffer_.end(), datagram.begin(), datagram.end());
  drain(out, true);
}

void FrameDecoder::endOfStream() {
  std::vector<Frame> none;
  drain(none, true);
}

void FrameDecoder::drain(std::vector<Frame>& out, bool final) {
  auto skipGarbage = [&](size_t n) {
    if (!inGarbage_) ++stats_.malformed;  // one event per contiguous run of bad bytes
    inGarbage_ = true;
    stats_.garbageBytes += n;
    start_ += n;
  };
  while (start_ < buffer_.size()) {
    const uint8_t* p = buffer_.data() + start_;
    const size_t avail = buffer_.size() - start_;
    if (!startsWithMagic(p, avail)) {
      // Skip to the next byte that could begin a magic.
      size_t k = 1;
      while (k < avail && !startsWithMagic(p + k, avail - k))
        ++k;
      skipGarbage(k);
      continue;
    }
    if (avail < kFrameHeaderBytes) break;
    size_t frameBytes = 0;
    if (!plausibleHeader(p, frameBytes)) {
      skipGarbage(1);
      continue;
    }
    if (avail < frameBytes) break;
    const uint32_t crc = get32(p + frameBytes - kFrameCrcBytes);
    if (crc != crc32({p, frameBytes - kFrameCrcBytes})) {
      skipGarbage(1);
      continue;
    }
    Frame f;
    f.type = FrameType(p[6]);
    f.flags = uint8_t(p[7] & ~kFrameFlagTruth);
    f.sequence = get32(p + 8);
    f.timestampUs = get64(p + 12);
    const size_t np = get16(p + 20), na = get16(p + 22);
    f.pressure.resize(np);
    f.accel.resize(na);
    const uint8_t* v = p + kFrameHeaderBytes;
    bool finite = true;
    for (size_t i = 0; i < np; ++i, v += 4) {
      f.pressure[i] = std::bit_cast<float>(get32(v));
      finite = finite && std::isfinite(f.pressure[i]);
    }
    for (size_t i = 0; i < na; ++i, v += 4) {
      f.accel[i] = std::bit_cast<float>(get32(v));
      finite = finite && std::isfinite(f.accel[i]);
    }
    if (p[7] & kFrameFlagTruth)
      f.truth = FrameTruth{int32_t(get32(v)), int16_t(get16(v + 4)), int16_t(get16(v + 6))};
    start_ += frameBytes;
    inGarbage_ = false;
    // A valid CRC over NaN/Inf readings or impossible labels: the sender is broken; never pass
    // garbage on.
    if (!finite || (f.truth && !validTruth(*f.truth))) {
      ++stats_.malformed;
      continue;
    }
    if (tracker_.accept(f, stats_)) {
      ++stats_.frames;
      out.push_back(std::move(f));
    }
  }
  if (final && start_ < buffer_.size()) {
    const uint8_t* p = buffer_.data() + start_;
    const size_t avail = buffer_.size() - start_;
    if (startsWithMagic(p, avail))
      ++stats_.truncated;
    else
      skipGarbage(avail);
    start_ = buffer_.size();
  }
  if (final) inGarbage_ = false;  // the next datagram/connection starts a new run
  // Compact so the buffer never grows beyond one partial frame plus one read.
  if (start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  } else if (start_ > 4096 && start_ * 2 > buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(start_));
    start_ = 0;
  }
}

namespace {

std::string_view nextToken(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t'))
    ++i;
  size_t j = i;
  while (j < s.size() && s[j] != ' ' && s[j] != '\t')
    ++j;
  std::string_view tok = s.substr(i, j - i);
  s.remove_prefix(j);
  return tok;
}

template <typename T>
bool parseNumber(std::string_view tok, T& value) {
  if (tok.empty()) return false;
  auto r = std::from_chars(tok.data(), tok.data() + tok.size(), value);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

}  // namespace

bool parseFrameText(std::string_view line, Frame& frame) {
  std::string_view rest = line;
  const std::string_view kind = nextToken(rest);
  Frame f;
  if (kind == "F" || kind == "F!")
    f.type = FrameType::Samples;
  else if (kind == "E" || kind == "E!")
    f.type = FrameType::EndOfStream;
  else
    return false;
  if (kind.size() == 2) f.flags |= kFrameFlagRestart;
  if (!parseNumber(nextToken(rest), f.sequence)) return false;
  if (!parseNumber(nextToken(rest), f.timestampUs)) return false;
  if (f.type == FrameType::Samples) {
    size_t np = 0, na = 0;
    if (!parseNumber(nextToken(rest), np) || !parseNumber(nextToken(rest), na)) return false;
    if (na > kMaxAccelValues || np > kMaxFrameValues) return false;
    f.pressure.resize(np);
    f.accel.resize(na);
    for (float& v : f.pressure)
      if (!parseNumber(nextToken(rest), v) || !std::isfinite(v)) return false;
    for (float& v : f.accel)
      if (!parseNumber(nextToken(rest), v) || !std::isfinite(v)) return false;
    std::string_view rest2 = rest;
    if (nextToken(rest2) == "T") {  // the optional true labels
      FrameTruth t;
      if (!parseNumber(nextToken(rest2), t.trial) || !parseNumber(nextToken(rest2), t.emotion) ||
          !parseNumber(nextToken(rest2), t.gesture) || !validTruth(t))
        return false;
      f.truth = t;
      rest = rest2;
    }
  }
  if (!nextToken(rest).empty()) return false;  // more values than the counts announce
  frame = std::move(f);
  return true;
}

void TextFrameDecoder::parseLine(std::string_view line, std::vector<Frame>& out, bool last) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  size_t i = 0;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
    ++i;
  if (i == line.size() || line[i] == '#') return;
  Frame f;
  if (!parseFrameText(line, f)) {
    ++(last ? stats_.truncated : stats_.malformed);
    return;
  }
  if (tracker_.accept(f, stats_)) {
    ++stats_.frames;
    out.push_back(std::move(f));
  }
}

void TextFrameDecoder::feed(std::string_view text, std::vector<Frame>& out) {
  stats_.bytes += text.size();
  while (!text.empty()) {
    const size_t nl = text.find('\n');
    if (nl == std::string_view::npos) {
      if (!discarding_) partial_.append(text);
      if (partial_.size() > kMaxTextLine) {
        ++stats_.malformed;
        partial_.clear();
        discarding_ = true;
      }
      return;
    }
    if (discarding_) {
      discarding_ = false;
    } else if (partial_.empty()) {
      parseLine(text.substr(0, nl), out, false);
    } else {
      partial_.append(text.substr(0, nl));
      if (partial_.size() > kMaxTextLine)
        ++stats_.malformed;
      else
        parseLine(partial_, out, false);
      partial_.clear();
    }
    text.remove_prefix(nl + 1);
  }
}

void TextFrameDecoder::endOfStream(std::vector<Frame>& out) {
  if (!discarding_ && !partial_.empty()) parseLine(partial_, out, true);
  partial_.clear();
  discarding_ = false;
}

}  // namespace ta
