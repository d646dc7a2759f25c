#pragma once
// Seed corpora written from the library's own writers (so seeds follow the formats as they
// evolve): valid inputs of every kind the parsers accept, small enough to mutate quickly.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/stream_protocol.hpp"

namespace ta::fuzz {

inline void writeSeed(const std::filesystem::path& dir, const std::string& name,
                      std::string_view bytes) {
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline std::vector<Frame> seedFrames(int count, int channels, bool accel) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    Frame f;
    f.sequence = uint32_t(100 + i);
    f.timestampUs = 20000ull * uint64_t(i);
    f.flags = i == 0 ? kFrameFlagRestart : 0;
    for (int c = 0; c < channels; ++c)
      f.pressure.push_back(float((c * 37 + i * 11) % 1024));
    if (accel) f.accel = {0.01f * float(i), -0.02f, 0.98f};
    frames.push_back(std::move(f));
  }
  return frames;
}

inline void writeStreamSeeds(const std::filesystem::path& corpus) {
  struct Case {
    const char* name;
    int count, channels;
    bool accel;
  };
  for (const Case& c :
       {Case{"five_frames_56ch_accel", 5, 56, true}, Case{"three_frames_4ch", 3, 4, false},
        Case{"one_frame_100ch", 1, 100, false}}) {
    std::vector<Frame> frames = seedFrames(c.count, c.channels, c.accel);
    std::vector<uint8_t> bin{0};  // first byte: chunking selector of the binary target
    std::string text;
    for (const Frame& f : frames) {
      encodeFrame(f, bin);
      text += encodeFrameText(f);
    }
    Frame end;
    end.type = FrameType::EndOfStream;
    end.sequence = frames.back().sequence + 1;
    end.timestampUs = frames.back().timestampUs + 20000;
    encodeFrame(end, bin);
    text += encodeFrameText(end);
    writeSeed(corpus / "stream_binary", c.name,
              std::string_view(reinterpret_cast<const char*>(bin.data()), bin.size()));
    bin[0] = 13;  // chunked variant
    writeSeed(corpus / "stream_binary", std::string(c.name) + "_chunked",
              std::string_view(reinterpret_cast<const char*>(bin.data()), bin.size()));
    writeSeed(corpus / "stream_text", c.name, text);
    writeSeed(corpus / "stream_text", std::string(c.name) + "_split",
              "# comment line\r\n" + text.substr(0, text.size() / 2) + "|" +
                  text.substr(text.size() / 2));
  }
}

inline void writeSeedCorpora(const std::filesystem::path& corpus) {
  writeStreamSeeds(corpus);
}

}  // namespace ta::fuzz
