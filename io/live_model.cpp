#include "io/live_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/features/features.hpp"
#include "io/atomic_file.hpp"

namespace ta::io {

namespace {

constexpr char kFileMagic[8] = {'T', 'A', 'L', 'I', 'V', 'E', '1', '\n'};

void putU64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i)
    s.push_back(char(uint8_t(v >> (8 * i))));
}

uint64_t getU64(const std::string& s, size_t at) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= uint64_t(uint8_t(s[at + size_t(i)])) << (8 * i);
  return v;
}

uint32_t crcOf(const std::string& s, size_t n) {
  return crc32({reinterpret_cast<const uint8_t*>(s.data()), n});
}

std::string formatValue(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// A conditional probability table, one distribution per row: every value finite and in [0, 1],
// every row summing to 1 (within what its decimal form in the header can lose).
void requireProbabilityRows(const Eigen::MatrixXd& table, const std::vector<std::string>& rowNames,
                            const std::vector<Emotion>& columns, const std::string& where) {
  constexpr double kSumTolerance = 1e-6;
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    const std::string row = where + ", row " + std::to_string(r + 1) +
                            (size_t(r) < rowNames.size() ? " (" + rowNames[size_t(r)] + ")" : "");
    for (Eigen::Index c = 0; c < table.cols(); ++c) {
      const double v = table(r, c);
      if (!(v >= 0 && v <= 1))
        throw InputError(
            row + ", column " + std::to_string(c + 1) +
                (size_t(c) < columns.size() ? " (" + columns[size_t(c)].name + ")" : ""),
            "value " + formatValue(v) + " is not a probability; expected 0..1");
    }
    const double sum = table.row(r).sum();
    if (!(std::abs(sum - 1) <= kSumTolerance))
      throw InputError(row, "the probabilities sum to " + formatValue(sum) +
                                "; expected a distribution summing to 1");
  }
}

nlohmann::json parametersJson(const HyperParameters& p) {
  return {{"rounds", p.rounds},
          {"depth", p.depth},
          {"eta", p.eta},
          {"subsample", p.subsample},
          {"colsample", p.colsample},
          {"cost", p.cost},
          {"gamma_factor", p.gammaFactor},
          {"neighbours", p.neighbours}};
}

HyperParameters parametersOf(const nlohmann::json& j) {
  HyperParameters p;
  p.rounds = j.at("rounds").get<int>();
  p.depth = j.at("depth").get<int>();
  p.eta = j.at("eta").get<double>();
  p.subsample = j.at("subsample").get<double>();
  p.colsample = j.at("colsample").get<double>();
  p.cost = j.at("cost").get<double>();
  p.gammaFactor = j.at("gamma_factor").get<double>();
  p.neighbours = j.at("neighbours").get<int>();
  return p;
}

// The three sections after the magic (header, emotion model, gesture model) and the checksum.
// A section that runs past the end is named (a truncated file); then the checksum is checked.
struct Sections {
  std::string header, emotion, gesture;
};
Sections readSections(const std::string& bytes, const std::string& source) {
  if (bytes.size() < sizeof kFileMagic + 8 * 3 + 4 || std::memcmp(bytes.data(), kFileMagic, 8) != 0)
    throw InputError(source, "a TouchAffect live model (from `touchaffect train`)");
  const size_t body = bytes.size() - 4;
  size_t at = sizeof kFileMagic;
  auto section = [&](const char* name) {
    if (at + 8 > body)
      throw InputError(source + ": " + name + " section",
                       "its length at byte " + std::to_string(at) + " (the file is truncated)");
    const uint64_t n = getU64(bytes, at);
    at += 8;
    if (n > body - at)
      throw InputError(source + ": " + name + " section",
                       std::to_string(n) + " bytes at byte " + std::to_string(at) + ", " +
                           std::to_string(body - at) + " left (the file is truncated)");
    std::string s = bytes.substr(at, size_t(n));
    at += size_t(n);
    return s;
  };
  Sections out;
  out.header = section("header");
  out.emotion = section("emotion model");
  out.gesture = section("gesture model");
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i)
    stored |= uint32_t(uint8_t(bytes[body + size_t(i)])) << (8 * i);
  if (at != body || stored != crcOf(bytes, body))
    throw InputError(source, "an intact model file (checksum mismatch: truncated or corrupt)");
  return out;
}

}  // namespace

std::string serializeLiveModel(const LiveModel& m) {
  using nlohmann::json;
  json h;
  h["format"] = "touchaffect live model";
  // Version 1 holds forests (and stays byte-for-byte what it was); version 2 any learner.
  h["version"] = m.emotion.isForest() ? 1 : 2;
  h["description"] = m.description;
  h["sample_rate"] = m.sampleRate;
  json channels = json::array();
  for (const PressureChannel& c : m.layout.pressure)
    channels.push_back({{"name", c.name},
                        {"region", c.region},
                        {"position", {c.position.x(), c.position.y(), c.position.z()}}});
  h["layout"] = {{"pressure", channels},
                 {"accelerometer", m.layout.hasAccelerometer},
                 {"grid_rows", m.layout.gridRows},
                 {"grid_cols", m.layout.gridCols},
                 {"pressure_full_scale", m.layout.pressureFullScale}};
  json emotions = json::array();
  for (const Emotion& e : m.emotions)
    emotions.push_back(
        {{"name", e.name}, {"code", e.code}, {"valence", e.valence}, {"arousal", e.arousal}});
  h["emotions"] = emotions;
  h["emotions_on_affect_grid"] = m.emotionsOnAffectGrid;
  h["gestures"] = m.gestures;
  h["features"] = {
      {"set", featureSetName(m.features.set)},
      {"top_channels", m.features.topChannels},
      {"variance_divisor", m.features.varianceDivisor == VarianceDivisor::Population ? "T" : "T-1"},
      {"exclude_dc_bin", m.features.excludeDcBin},
      {"location_features", m.features.locationFeatures}};
  json priors = json::array();
  for (Eigen::Index g = 0; g < m.emotionGivenGesture.rows(); ++g) {
    std::vector<double> row(size_t(m.emotionGivenGesture.cols()));
    for (Eigen::Index e = 0; e < m.emotionGivenGesture.cols(); ++e)
      row[size_t(e)] = m.emotionGivenGesture(g, e);
    priors.push_back(row);
  }
  h["emotion_given_gesture"] = priors;
  if (!m.emotion.isForest()) {
    h["learner"] = learnerName(m.emotion.kind());
    h["emotion_parameters"] = parametersJson(m.emotion.parameters());
    if (m.gesture) h["gesture_parameters"] = parametersJson(m.gesture->parameters());
  }

  const std::string header = h.dump();
  const std::string emotion = m.emotion.serialize();
  const std::string gesture = m.gesture ? m.gesture->serialize() : std::string();
  std::string out(kFileMagic, sizeof kFileMagic);
  putU64(out, header.size());
  out += header;
  putU64(out, emotion.size());
  out += emotion;
  putU64(out, gesture.size());
  out += gesture;
  const uint32_t crc = crcOf(out, out.size());
  for (int i = 0; i < 4; ++i)
    out.push_back(char(uint8_t(crc >> (8 * i))));
  return out;
}

namespace {

// What the header says of the models beside the bundle's other fields.
struct ModelKinds {
  LearnerKind kind = LearnerKind::Forest;
  HyperParameters emotion, gesture;
};

ModelKinds readHeader(const std::string& header, const std::string& source, LiveModel& m) {
  ModelKinds out;
  try {
    const nlohmann::json h = nlohmann::json::parse(header);
    const int version = h.at("version").get<int>();
    if (version != 1 && version != 2)
      throw InputError(source + ": header.version", "version 1 or 2 (this TouchAffect's)");
    if (version == 2) {
      const std::string name = h.at("learner").get<std::string>();
      const std::optional<LearnerKind> kind = parseLearner(name);
      if (!kind || *kind == LearnerKind::Forest)
        throw InputError(
            source + ": header.learner",
            "one of " + learnerNameList() + " other than the forest, got '" + name + "'");
      out.kind = *kind;
      out.emotion = parametersOf(h.at("emotion_parameters"));
      if (h.contains("gesture_parameters")) out.gesture = parametersOf(h.at("gesture_parameters"));
    }
    m.description = h.value("description", "");
    m.sampleRate = h.at("sample_rate").get<double>();
    if (!(m.sampleRate > 0) || !std::isfinite(m.sampleRate))
      throw InputError(source + ": header.sample_rate", "a rate > 0 Hz");
    const auto& l = h.at("layout");
    for (const auto& c : l.at("pressure")) {
      PressureChannel pc;
      pc.name = c.at("name").get<std::string>();
      pc.region = c.at("region").get<std::string>();
      const auto p = c.at("position").get<std::vector<float>>();
      if (p.size() != 3) throw InputError(source + ": header.layout", "3-D channel positions");
      pc.position = {p[0], p[1], p[2]};
      m.layout.pressure.push_back(pc);
    }
    m.layout.hasAccelerometer = l.at("accelerometer").get<bool>();
    m.layout.gridRows = l.at("grid_rows").get<int>();
    m.layout.gridCols = l.at("grid_cols").get<int>();
    m.layout.pressureFullScale = l.at("pressure_full_scale").get<float>();
    for (const auto& e : h.at("emotions"))
      m.emotions.push_back({e.at("name").get<std::string>(), e.at("code").get<std::string>(),
                            e.at("valence").get<int>(), e.at("arousal").get<int>()});
    m.emotionsOnAffectGrid = h.at("emotions_on_affect_grid").get<bool>();
    m.gestures = h.at("gestures").get<std::vector<std::string>>();
    const auto& f = h.at("features");
    const std::string set = f.at("set").get<std::string>();
    m.features.set = set == "grid"         ? FeatureSet::Grid
                     : set == "paper+grid" ? FeatureSet::PaperAndGrid
                                           : FeatureSet::Paper;
    m.features.topChannels = f.at("top_channels").get<int>();
    m.features.varianceDivisor = f.at("variance_divisor").get<std::string>() == "T"
                                     ? VarianceDivisor::Population
                                     : VarianceDivisor::SampleMinusOne;
    m.features.excludeDcBin = f.at("exclude_dc_bin").get<bool>();
    m.features.locationFeatures = f.at("location_features").get<bool>();
    const auto& pr = h.at("emotion_given_gesture");
    if (!pr.empty()) {
      m.emotionGivenGesture.resize(Eigen::Index(pr.size()), Eigen::Index(m.emotions.size()));
      for (size_t g = 0; g < pr.size(); ++g) {
        const auto row = pr[g].get<std::vector<double>>();
        if (row.size() != m.emotions.size())
          throw InputError(source + ": header.emotion_given_gesture", "one value per emotion");
        for (size_t e = 0; e < row.size(); ++e)
          m.emotionGivenGesture(Eigen::Index(g), Eigen::Index(e)) = row[e];
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": header", std::string("a valid model header (") + e.what() + ")");
  }
  return out;
}

// The header describes a valid layout and exactly the features the models were trained on: the
// live recognizer computes features from it for every frame.
void checkHeader(const LiveModel& m, const std::string& source) {
  if (m.emotionGivenGesture.size() > 0 &&
      m.emotionGivenGesture.rows() != Eigen::Index(m.gestures.size()))
    throw InputError(source + ": header.emotion_given_gesture",
                     "one row per gesture (" + std::to_string(m.gestures.size()) + "), got " +
                         std::to_string(m.emotionGivenGesture.rows()));
  requireProbabilityRows(m.emotionGivenGesture, m.gestures, m.emotions,
                         source + ": header.emotion_given_gesture");
  // The live recognizer computes features from the header's layout and options for every frame:
  // they must describe a valid layout and exactly the features the forests were trained on.
  Study shape;
  shape.layout = m.layout;
  validateStudy(shape, source + ": header.layout");
  if (!(m.layout.pressureFullScale > 0) || !std::isfinite(m.layout.pressureFullScale))
    throw InputError(source + ": header.layout.pressure_full_scale", "a positive number");
  const int maxTop = std::max(FeatureOptions{}.topChannels, m.layout.channelCount());
  if (m.features.topChannels < 0 || m.features.topChannels > maxTop)
    throw InputError(source + ": header.features.top_channels", "0.." + std::to_string(maxTop));
  if (m.features.set != FeatureSet::Paper && !m.layout.isGrid())
    throw InputError(source + ": header.features.set", "grid features only on a grid layout");
  if (m.emotionsOnAffectGrid)
    for (const Emotion& e : m.emotions)
      if (e.valence < -1 || e.valence > 1 || e.arousal < -1 || e.arousal > 1)
        throw InputError(source + ": header.emotions", "affect-grid coordinates in -1..1");
}

void readModels(const Sections& s, const ModelKinds& kinds, const std::string& source,
                LiveModel& m) {
  const bool forest = kinds.kind == LearnerKind::Forest;
  const std::string what = forest ? "forest" : std::string(learnerName(kinds.kind)) + " model";
  m.emotion = TrainedModel::deserialize(kinds.kind, kinds.emotion, s.emotion,
                                        source + ": emotion " + (forest ? "forest" : "model"));
  Study shape;
  shape.layout = m.layout;
  const size_t featureCount = featureNames(shape, m.features).size();
  if (size_t(m.emotion.featureCount()) != featureCount)
    throw InputError(source, "models on the " + std::to_string(featureCount) +
                                 " features the header describes (the emotion " + what + " has " +
                                 std::to_string(m.emotion.featureCount()) + ")");
  if (m.emotion.classCount() != int(m.emotions.size()))
    throw InputError(source, "an emotion " + what + " with one class per emotion");
  if (!s.gesture.empty()) {
    m.gesture = TrainedModel::deserialize(kinds.kind, kinds.gesture, s.gesture,
                                          source + ": gesture " + (forest ? "forest" : "model"));
    if (m.gesture->classCount() != int(m.gestures.size()))
      throw InputError(source, "a gesture " + what + " with one class per gesture");
    if (m.gesture->featureCount() != m.emotion.featureCount())
      throw InputError(source, "emotion and gesture " + what + "s on the same features");
  }
}

}  // namespace

LiveModel deserializeLiveModel(const std::string& bytes, const std::string& source) {
  const Sections sections = readSections(bytes, source);
  LiveModel m;
  const ModelKinds kinds = readHeader(sections.header, source, m);
  checkHeader(m, source);
  readModels(sections, kinds, source, m);
  return m;
}

void saveLiveModel(const LiveModel& model, const std::string& path) {
  writeFileAtomically(path, serializeLiveModel(model));
}

LiveModel loadLiveModel(const std::string& path) {
  return deserializeLiveModel(readFile(path, kMaxInputBytes, "model bundle"), path);
}

}  // namespace ta::io
