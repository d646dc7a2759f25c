// Live model bundles with every learner (io/live_model, core/learners/trained_model): a bundle of
// each learner reloads and predicts exactly what the model in memory predicted, a live session
// recognises a simulated stream with a non-forest bundle, forest bundles keep their version-1
// bytes, and truncated or corrupt bundles are refused naming the file and the field.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>

#include "core/error.hpp"
#include "core/live/recognizer.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/simulator/simulator.hpp"
#include "io/atomic_file.hpp"
#include "io/live_model.hpp"

namespace ta {
namespace {

const Study& smallStudy() {
  static const Study s = [] {
    SimulatorOptions so;
    so.participants = 3;
    so.scale = 0.5;
    so.threads = 1;
    return simulateStudy(so);
  }();
  return s;
}

const FeatureMatrix& smallFeatures() {
  static const FeatureMatrix x = extractFeatures(smallStudy(), FeatureOptions{});
  return x;
}

LiveModel trainWith(LearnerKind kind, bool tune = false) {
  LiveTrainOptions o;
  o.learner.kind = kind;
  o.learner.tune = tune;
  o.forest.trees = 30;
  o.forest.threads = 1;
  std::vector<int> all(smallStudy().trials.size());
  std::iota(all.begin(), all.end(), 0);
  return trainLiveModel(smallStudy(), smallFeatures(), all, o);
}

// One untuned model of each learner, trained once per test program. Never destroyed: an XGBoost
// booster freed during static destruction may outlive the library's own globals.
const LiveModel& modelOf(LearnerKind kind) {
  static auto* models = new std::map<LearnerKind, LiveModel>();
  auto it = models->find(kind);
  if (it == models->end()) it = models->emplace(kind, trainWith(kind)).first;
  return it->second;
}

uint32_t crc(const std::string& bytes) {
  return crc32({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
}

// Replaces section `index` (0 header, 1 emotion, 2 gesture) and recomputes the checksum.
std::string withSection(const std::string& bundle, int index, const std::string& replacement) {
  size_t at = 8;
  std::string out = bundle.substr(0, 8);
  for (int s = 0; s < 3; ++s) {
    uint64_t n = 0;
    std::memcpy(&n, bundle.data() + at, 8);
    const std::string body = s == index ? replacement : bundle.substr(at + 8, size_t(n));
    const uint64_t m = body.size();
    out.append(reinterpret_cast<const char*>(&m), 8);
    out += body;
    at += 8 + size_t(n);
  }
  const uint32_t c = crc(out);
  out.append(reinterpret_cast<const char*>(&c), 4);
  return out;
}

std::string sectionOf(const std::string& bundle, int index) {
  size_t at = 8;
  for (int s = 0;; ++s) {
    uint64_t n = 0;
    std::memcpy(&n, bundle.data() + at, 8);
    if (s == index) return bundle.substr(at + 8, size_t(n));
    at += 8 + size_t(n);
  }
}

class EveryLearnerBundle : public ::testing::TestWithParam<LearnerKind> {};

TEST_P(EveryLearnerBundle, ReloadsAndPredictsExactlyAsInMemory) {
  const LiveModel& m = modelOf(GetParam());
  ASSERT_EQ(m.emotion.kind(), GetParam());
  ASSERT_TRUE(m.gesture.has_value());
  const std::string bytes = io::serializeLiveModel(m);
  const LiveModel back = io::deserializeLiveModel(bytes, "model.talive");
  ASSERT_EQ(back.emotion.kind(), GetParam());
  EXPECT_EQ(back.emotion.parameters().describe(GetParam()),
            m.emotion.parameters().describe(GetParam()));
  const FeatureMatrix& x = smallFeatures();
  const Eigen::MatrixXf before = m.emotion.predictProbabilities(x);
  EXPECT_EQ(before.rows(), x.rows());
  EXPECT_TRUE(before.cwiseEqual(back.emotion.predictProbabilities(x)).all());
  EXPECT_TRUE(
      m.gesture->predictProbabilities(x).cwiseEqual(back.gesture->predictProbabilities(x)).all());
  // What loads writes the same bundle again.
  EXPECT_EQ(io::serializeLiveModel(back), bytes);
}

INSTANTIATE_TEST_SUITE_P(Learners, EveryLearnerBundle,
                         ::testing::Values(LearnerKind::Forest, LearnerKind::Boosting,
                                           LearnerKind::Svm, LearnerKind::Logistic,
                                           LearnerKind::Knn),
                         [](const auto& p) { return std::string(learnerName(p.param)); });

TEST(LearnerBundle, TunedChoiceIsStoredInTheHeader) {
  const LiveModel m = trainWith(LearnerKind::Knn, true);
  const LiveModel back = io::deserializeLiveModel(io::serializeLiveModel(m), "model.talive");
  EXPECT_EQ(back.emotion.parameters().neighbours, m.emotion.parameters().neighbours);
  EXPECT_NE(m.description.find("knn (k "), std::string::npos) << m.description;
}

TEST(LearnerBundle, ForestBundlesKeepTheirVersionOneBytes) {
  // Bundles written before other learners could be stored (the fuzz corpus' seeds) load and
  // write back byte for byte.
  const std::filesystem::path dir =
      std::filesystem::path(TOUCHAFFECT_SOURCE_DIR) / "tests/fuzz/corpus/live_model";
  int checked = 0;
  for (const char* name : {"emotion_gesture", "emotion_only"}) {
    const std::string seed = io::readFile((dir / name).string(), 1 << 26, "seed");
    const std::string bytes = seed.substr(1);
    const LiveModel m = io::deserializeLiveModel(bytes, name);
    EXPECT_TRUE(m.emotion.isForest());
    EXPECT_EQ(io::serializeLiveModel(m), bytes) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 2);
  const std::string header = sectionOf(io::serializeLiveModel(modelOf(LearnerKind::Forest)), 0);
  EXPECT_NE(header.find("\"version\":1"), std::string::npos);
  EXPECT_EQ(header.find("learner"), std::string::npos);
}

std::string errorOf(const std::string& bytes) {
  try {
    io::deserializeLiveModel(bytes, "model.talive");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LearnerBundle, TruncatedOrCorruptBundlesNameTheFileAndField) {
  const std::string bytes = io::serializeLiveModel(modelOf(LearnerKind::Svm));
  const std::string cut = errorOf(bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(cut.find("model.talive: gesture model section"), std::string::npos) << cut;
  EXPECT_NE(cut.find("truncated"), std::string::npos) << cut;

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_NE(errorOf(flipped).find("checksum mismatch"), std::string::npos);

  // Inside a section, with an intact checksum: the learner's own field is named.
  const std::string emotion = sectionOf(bytes, 1);
  const std::string shortened =
      errorOf(withSection(bytes, 1, emotion.substr(0, emotion.size() - 9)));
  EXPECT_NE(shortened.find("model.talive: emotion model: "), std::string::npos) << shortened;
  EXPECT_NE(shortened.find("truncated"), std::string::npos) << shortened;
  std::string badClasses = emotion;
  badClasses[0] = 0;  // zero classes
  const std::string classes = errorOf(withSection(bytes, 1, badClasses));
  EXPECT_NE(classes.find("model.talive: emotion model: classes"), std::string::npos) << classes;

  const std::string boost = io::serializeLiveModel(modelOf(LearnerKind::Boosting));
  std::string booster = sectionOf(boost, 2);
  booster.replace(booster.size() - 40, 40, std::string(40, 'x'));
  const std::string xgb = errorOf(withSection(boost, 2, booster));
  EXPECT_NE(xgb.find("model.talive: gesture model: booster"), std::string::npos) << xgb;

  std::string header = sectionOf(bytes, 0);
  header.replace(header.find("\"learner\":\"svm\""), 15, "\"learner\":\"mlp\"");
  const std::string learner = errorOf(withSection(bytes, 0, header));
  EXPECT_NE(learner.find("model.talive: header.learner"), std::string::npos) << learner;
}

TEST(LearnerBundle, LiveRecognisesASimulatedStreamWithALogisticBundle) {
  auto model = std::make_shared<const LiveModel>(io::deserializeLiveModel(
      io::serializeLiveModel(modelOf(LearnerKind::Logistic)), "model.talive"));
  VirtualRobotOptions vo;
  vo.trials.resize(12);
  std::iota(vo.trials.begin(), vo.trials.end(), 0);
  VirtualRobot robot(smallStudy(), vo);
  LiveRecognizer recognizer(model);
  Frame f;
  int lastTrial = -1, decisions = 0, correct = 0;
  while (robot.next(f)) {
    if (robot.currentTrial() >= 0) lastTrial = robot.currentTrial();
    if (!recognizer.push(f)) continue;
    const LiveEstimate& e = recognizer.estimate();
    if (!(e.final && e.valid)) continue;
    ASSERT_EQ(e.emotionProbabilities.size(), model->emotions.size());
    ASSERT_EQ(e.gestureProbabilities.size(), model->gestures.size());
    ++decisions;
    correct += lastTrial >= 0 && e.emotion == smallStudy().trials[size_t(lastTrial)].emotion;
  }
  EXPECT_GE(decisions, 10);
  // Trained on these very trials: well above chance (1/9).
  EXPECT_GT(double(correct) / double(decisions), 0.3) << correct << "/" << decisions;
}

}  // namespace
}  // namespace ta
