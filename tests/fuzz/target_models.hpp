#pragma once
// Fuzz targets for saved models: the Random Forest file (core/forest/forest.hpp) and the live model
// bundle (io/live_model.hpp). Both carry a checksum, which would stop nearly every mutation at
// the first check: when bit 0 of the first input byte is set, the target recomputes the checksum
// over the mutated bytes, so the structural checks behind it get fuzzed too.
// A model that loads must be usable: predictions of the right shape, and (for the bundle) a live
// recognizer that runs on frames of the model's own layout.
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "core/forest/forest.hpp"
#include "core/live/recognizer.hpp"
#include "core/live/stream_protocol.hpp"
#include "io/live_model.hpp"
#include "tests/fuzz/common.hpp"

namespace ta::fuzz {

inline uint64_t fnv1a64(const char* data, size_t size) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < size; ++i) {
    h ^= uint8_t(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

// Forest files end with the FNV-1a 64 of everything before it (little-endian).
inline void fixForestChecksum(std::string& bytes) {
  if (bytes.size() < 8) return;
  const uint64_t h = fnv1a64(bytes.data(), bytes.size() - 8);
  for (int i = 0; i < 8; ++i)
    bytes[bytes.size() - 8 + size_t(i)] = char(uint8_t(h >> (8 * i)));
}

// Live model bundles end with the CRC-32 of everything before it (little-endian).
inline void fixLiveModelChecksum(std::string& bytes) {
  if (bytes.size() < 4) return;
  const uint32_t c = crc32({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size() - 4});
  for (int i = 0; i < 4; ++i)
    bytes[bytes.size() - 4 + size_t(i)] = char(uint8_t(c >> (8 * i)));
}

inline void checkPredictions(const Forest& f) {
  TA_FUZZ_CHECK(f.classCount() >= 1 && f.featureCount() >= 1 && f.treeCount() >= 1);
  // Every prediction allocates rows x classes votes: a file may not declare millions of classes
  // (regressions/forest/huge_class_count_timeout: 8 M classes in 749 bytes).
  TA_FUZZ_CHECK(f.classCount() <= (1 << 16));
  // Ordinary, extreme and non-finite feature values: every row still reaches a leaf.
  FeatureMatrix x(4, f.featureCount());
  for (int j = 0; j < f.featureCount(); ++j) {
    x(0, j) = float(j % 7) - 3.0f;
    x(1, j) = 1e30f;
    x(2, j) = -std::numeric_limits<float>::infinity();
    x(3, j) = std::numeric_limits<float>::quiet_NaN();
  }
  const Eigen::MatrixXi votes = f.voteCounts(x);
  TA_FUZZ_CHECK(votes.rows() == 4 && votes.cols() == f.classCount());
  for (int i = 0; i < 4; ++i)
    TA_FUZZ_CHECK(votes.row(i).sum() == f.treeCount());
  const std::vector<int> decided = f.predict(x);
  for (int d : decided)
    TA_FUZZ_CHECK(d >= 0 && d < f.classCount());
}

// Another learner (a version-2 bundle): probabilities of the right shape for an ordinary row.
inline void checkPredictions(const TrainedModel& m) {
  if (m.isForest()) return checkPredictions(m.forest());
  TA_FUZZ_CHECK(m.classCount() >= 1 && m.classCount() <= (1 << 16) && m.featureCount() >= 1);
  FeatureMatrix x(1, m.featureCount());
  for (int j = 0; j < m.featureCount(); ++j)
    x(0, j) = float(j % 7) - 3.0f;
  const Eigen::MatrixXf p = m.predictProbabilities(x);
  TA_FUZZ_CHECK(p.rows() == 1 && p.cols() == m.classCount());
}

inline void fuzzForest(std::string_view data) {
  if (data.empty()) return;
  const bool fix = uint8_t(data[0]) & 1;
  std::string bytes(data.substr(1));
  if (fix) fixForestChecksum(bytes);
  const Forest f = Forest::deserialize(bytes, "fuzz.forest");
  checkPredictions(f);
  // The format is canonical: what loads re-serializes to the same bytes.
  TA_FUZZ_CHECK(f.serialize() == bytes);
  TA_FUZZ_CHECK(int(f.impurityImportance().size()) == f.featureCount());
}

inline void fuzzLiveModel(std::string_view data) {
  if (data.empty()) return;
  const bool fix = uint8_t(data[0]) & 1;
  std::string bytes(data.substr(1));
  if (fix) fixLiveModelChecksum(bytes);
  auto model = std::make_shared<const LiveModel>(io::deserializeLiveModel(bytes, "fuzz.model"));
  checkPredictions(model->emotion);
  if (model->gesture) checkPredictions(*model->gesture);

  // A model that loads drives a live session: a touch of 1.5 s, then release.
  LiveRecognizer recognizer(model);
  const int channels = model->layout.channelCount();
  Frame frame;
  frame.pressure.assign(size_t(channels), 0.0f);
  if (model->layout.hasAccelerometer) frame.accel = {0.0f, 0.0f, 1.0f};
  const int touchFrames = int(std::min(200.0, 1.5 * model->sampleRate)) + 1;
  for (int i = 0; i < touchFrames + 40; ++i) {
    const bool touching = i < touchFrames;
    for (int c = 0; c < channels; ++c)
      frame.pressure[size_t(c)] = touching ? float(200 + (c * 37 + i * 11) % 500) : 0.0f;
    frame.sequence = uint32_t(i);
    frame.timestampUs = uint64_t(i) * 20000;
    recognizer.push(frame);
    const LiveEstimate& e = recognizer.estimate();
    if (e.valid) {
      TA_FUZZ_CHECK(e.emotionProbabilities.size() == model->emotions.size());
      TA_FUZZ_CHECK(e.emotion >= 0 && e.emotion < int(model->emotions.size()));
    }
  }
  TA_FUZZ_CHECK(recognizer.mismatchedFrames() == 0);
}

}  // namespace ta::fuzz
