#include "io/protocol_file.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "core/simulator/simulator.hpp"
#include "io/atomic_file.hpp"

namespace ta::io {
namespace {

constexpr int kMaxRepetitions = 1000;
constexpr double kMaxSeconds = 3600;
constexpr int kMaxChannels = 100000;
constexpr int kMaxBodyChannels = 4096;  // the simulated body's limit
constexpr size_t kMaxListSize = 10000;

// Field access with errors naming the file and the JSON path.
struct Fields {
  const std::string& source;

  [[noreturn]] void fail(const std::string& path, const std::string& expected) const {
    throw InputError(source + ": " + path, expected);
  }
  const nlohmann::json* find(const nlohmann::json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  std::string text(const nlohmann::json& obj, const char* key, const std::string& path,
                   const std::string& fallback, bool required = false) const {
    const nlohmann::json* v = find(obj, key);
    if (!v) {
      if (required) fail(path + "." + key, "a string (required)");
      return fallback;
    }
    if (!v->is_string()) fail(path + "." + key, "a string");
    return v->get<std::string>();
  }
  bool flag(const nlohmann::json& obj, const char* key, const std::string& path,
            bool fallback) const {
    const nlohmann::json* v = find(obj, key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(path + "." + key, "true or false");
    return v->get<bool>();
  }
  int64_t integer(const nlohmann::json& obj, const char* key, const std::string& path,
                  int64_t fallback, int64_t lo, int64_t hi) const {
    const nlohmann::json* v = find(obj, key);
    if (!v) return fallback;
    const std::string range = "an integer " + std::to_string(lo) + ".." + std::to_string(hi);
    if (!v->is_number_integer()) fail(path + "." + key, range);
    const int64_t x = v->is_number_unsigned() && v->get<uint64_t>() > uint64_t(INT64_MAX)
                          ? INT64_MAX
                          : v->get<int64_t>();
    if (x < lo || x > hi) fail(path + "." + key, range + ", got " + v->dump());
    return x;
  }
  double number(const nlohmann::json& obj, const char* key, const std::string& path,
                double fallback, double lo, double hi) const {
    const nlohmann::json* v = find(obj, key);
    if (!v) return fallback;
    const std::string range =
        "a number " + nlohmann::json(lo).dump() + ".." + nlohmann::json(hi).dump();
    if (!v->is_number()) fail(path + "." + key, range);
    const double x = v->get<double>();
    if (!(x >= lo && x <= hi)) fail(path + "." + key, range + ", got " + v->dump());
    return x;
  }
  const nlohmann::json& array(const nlohmann::json& obj, const char* key,
                              const std::string& path) const {
    const nlohmann::json* v = find(obj, key);
    if (!v || !v->is_array() || v->empty() || v->size() > kMaxListSize)
      fail(path + "." + key, "a non-empty list (at most " + std::to_string(kMaxListSize) + ")");
    return *v;
  }
};

std::vector<ProtocolEmotion> parseEmotions(const nlohmann::json& root, const Fields& f) {
  std::vector<ProtocolEmotion> out;
  std::set<std::string> codes;
  const nlohmann::json& list = f.array(root, "emotions", "");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "emotions[" + std::to_string(i) + "]";
    if (!list[i].is_object()) f.fail(path, "an object with a name");
    ProtocolEmotion e;
    e.name = f.text(list[i], "name", path, "", true);
    e.code = f.text(list[i], "code", path, "e" + std::to_string(i + 1));
    e.scenario = f.text(list[i], "scenario", path, "");
    e.valence = int(f.integer(list[i], "valence", path, 0, -1, 1));
    e.arousal = int(f.integer(list[i], "arousal", path, 0, -1, 1));
    if (e.name.empty() || e.code.empty()) f.fail(path, "a non-empty name and code");
    if (!codes.insert(e.code).second) f.fail(path + ".code", "a code used once, got " + e.code);
    out.push_back(e);
  }
  return out;
}

std::string upper(std::string s) {
  for (char& c : s)
    c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<ProtocolGesture> parseGestures(const nlohmann::json& root, const Fields& f) {
  std::vector<ProtocolGesture> out;
  std::set<std::string> names;
  const nlohmann::json& list = f.array(root, "gestures", "");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "gestures[" + std::to_string(i) + "]";
    ProtocolGesture g;
    if (list[i].is_string()) {
      g.name = list[i].get<std::string>();
    } else if (list[i].is_object()) {
      g.name = f.text(list[i], "name", path, "", true);
      g.description = f.text(list[i], "description", path, "");
      g.performed = f.flag(list[i], "performed", path, true);
    } else {
      f.fail(path, "a gesture name or an object with a name");
    }
    if (g.name.empty()) f.fail(path, "a non-empty name");
    if (!names.insert(upper(g.name)).second)
      f.fail(path + ".name", "a name used once, got " + g.name);
    out.push_back(g);
  }
  return out;
}

void parseSurveyAndRule(const nlohmann::json& root, const Fields& f, Protocol& p) {
  if (const nlohmann::json* s = f.find(root, "survey")) {
    if (s->is_boolean()) {
      p.survey = s->get<bool>();
    } else if (s->is_object()) {
      p.scaleMin = int(f.integer(*s, "min", "survey", 1, 1, 4));
      p.scaleMax = int(f.integer(*s, "max", "survey", 5, 2, 5));
      p.scaleLowLabel = f.text(*s, "low_label", "survey", p.scaleLowLabel);
      p.scaleHighLabel = f.text(*s, "high_label", "survey", p.scaleHighLabel);
      if (p.scaleMax <= p.scaleMin) f.fail("survey", "max > min (a scale within 1..5)");
    } else {
      f.fail("survey", "true, false or an object {min, max, low_label, high_label}");
    }
  }
  const nlohmann::json* perform = f.find(root, "perform");
  if (!perform) return;
  if (!perform->is_object()) f.fail("perform", "an object {rule, threshold | gestures}");
  const std::string rule = f.text(*perform, "rule", "perform", "threshold");
  if (rule == "threshold") {
    p.rule = PerformRule::Threshold;
    p.threshold = int(f.integer(*perform, "threshold", "perform", 4, p.scaleMin, p.scaleMax));
    if (!p.survey) f.fail("perform.rule", "a survey for the rule 'threshold'");
  } else if (rule == "list") {
    p.rule = PerformRule::List;
    const nlohmann::json& names = f.array(*perform, "gestures", "perform");
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string path = "perform.gestures[" + std::to_string(i) + "]";
      if (!names[i].is_string()) f.fail(path, "a gesture name");
      const int g = p.performedIndex(names[i].get<std::string>());
      if (g < 0) f.fail(path, "a performed gesture of 'gestures', got " + names[i].dump());
      p.performList.push_back(p.performedGestures()[size_t(g)]);
    }
  } else if (rule == "free") {
    p.rule = PerformRule::FreeTouch;
  } else {
    f.fail("perform.rule", "threshold, list or free, got '" + rule + "'");
  }
}

ProtocolSensors parseSensors(const nlohmann::json& root, const Fields& f) {
  ProtocolSensors s;
  const nlohmann::json* v = f.find(root, "sensors");
  if (!v) return s;
  if (!v->is_object()) f.fail("sensors", "an object {layout, channels, ...}");
  s.layout = f.text(*v, "layout", "sensors", s.layout);
  s.accelerometer = f.flag(*v, "accelerometer", "sensors", s.accelerometer);
  s.sampleRate = f.number(*v, "sample_rate", "sensors", s.sampleRate, 1, 100000);
  s.fullScale = float(f.number(*v, "full_scale", "sensors", s.fullScale, 1e-6, 1e12));
  if (s.layout == "grid") {
    const nlohmann::json* g = f.find(*v, "grid");
    if (!g || !g->is_array() || g->size() != 2 || !(*g)[0].is_number_integer() ||
        !(*g)[1].is_number_integer() || (*g)[0].get<int64_t>() < 1 || (*g)[1].get<int64_t>() < 1 ||
        (*g)[0].get<int64_t>() * (*g)[1].get<int64_t>() > kMaxChannels)
      f.fail("sensors.grid", "[rows, cols], each >= 1, at most 100000 channels");
    s.gridRows = int((*g)[0].get<int64_t>());
    s.gridCols = int((*g)[1].get<int64_t>());
    s.channels = s.gridRows * s.gridCols;
  } else if (s.layout == "haptic-creature") {
    s.channels = int(f.integer(*v, "channels", "sensors", 56, 1, kMaxBodyChannels));
  } else if (s.layout == "channels") {
    s.channels = int(f.integer(*v, "channels", "sensors", 56, 1, kMaxChannels));
  } else {
    f.fail("sensors.layout", "haptic-creature, grid or channels, got '" + s.layout + "'");
  }
  return s;
}

}  // namespace

Protocol parseProtocol(const std::string& text, const std::string& source) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, or out_of_range when a number overflows a double
    throw InputError(source, std::string("JSON (") + e.what() + ")");
  }
  if (!root.is_object()) throw InputError(source, "a JSON object (docs/recording.md)");
  const Fields f{source};
  Protocol p;
  p.name = f.text(root, "name", "", "protocol");
  p.instructions = f.text(root, "instructions", "", "");
  p.emotions = parseEmotions(root, f);
  p.gestures = parseGestures(root, f);
  if (p.performedGestures().empty()) f.fail("gestures", "at least one performed gesture");
  parseSurveyAndRule(root, f, p);
  p.repetitions = int(f.integer(root, "repetitions", "", 1, 1, kMaxRepetitions));
  p.trialSeconds = f.number(root, "trial_seconds", "", 10, 0.1, kMaxSeconds);
  p.restSeconds = f.number(root, "rest_seconds", "", 5, 0, kMaxSeconds);
  p.shuffleEmotions = f.flag(root, "shuffle_emotions", "", true);
  p.shuffleGestures = f.flag(root, "shuffle_gestures", "", true);
  p.seed = uint64_t(f.integer(root, "seed", "", 1, 0, INT64_MAX));
  p.sensors = parseSensors(root, f);
  return p;
}

Protocol loadProtocol(const std::string& path) {
  return parseProtocol(readFile(path, kMaxTableBytes, "protocol file"), path);
}

const std::string& paperProtocolJson() {
  static const std::string text = [] {
    nlohmann::json j;
    j["name"] = "Altun & MacLean 2015";
    j["instructions"] =
        "Thank you for taking part. The computer will guide you; nobody watches. For each "
        "emotion shown, imagine you feel it. First rate how likely you would be to touch the "
        "robot with each gesture while feeling it (1 = very unlikely, 5 = very likely). Then "
        "perform each gesture you rated 4 or 5 on the robot, while imagining the emotion, until "
        "the screen says rest.";
    nlohmann::json emotions = nlohmann::json::array();
    for (const Emotion& e : affectGridEmotions())
      emotions.push_back(
          {{"name", e.name}, {"code", e.code}, {"valence", e.valence}, {"arousal", e.arousal}});
    j["emotions"] = emotions;
    nlohmann::json gestures = nlohmann::json::array();
    const auto& recorded = paperGestures();
    for (const std::string& g : surveyGestures()) {
      nlohmann::json o = {{"name", g}};
      if (std::find(recorded.begin(), recorded.end(), g) == recorded.end()) o["performed"] = false;
      gestures.push_back(o);
    }
    j["gestures"] = gestures;
    j["survey"] = {
        {"min", 1}, {"max", 5}, {"low_label", "very unlikely"}, {"high_label", "very likely"}};
    j["perform"] = {{"rule", "threshold"}, {"threshold", 4}};
    j["repetitions"] = 1;
    j["trial_seconds"] = 10;
    j["rest_seconds"] = 5;
    j["seed"] = 1;
    j["sensors"] = {{"layout", "haptic-creature"},
                    {"channels", 56},
                    {"accelerometer", true},
                    {"sample_rate", 50},
                    {"full_scale", 1023}};
    return j.dump(2) + "\n";
  }();
  return text;
}

Protocol paperProtocol() {
  return parseProtocol(paperProtocolJson(), "the paper's protocol");
}

std::string protocolToJson(const Protocol& p) {
  nlohmann::json j;
  j["name"] = p.name;
  j["instructions"] = p.instructions;
  nlohmann::json emotions = nlohmann::json::array();
  for (const ProtocolEmotion& e : p.emotions)
    emotions.push_back({{"name", e.name},
                        {"code", e.code},
                        {"scenario", e.scenario},
                        {"valence", e.valence},
                        {"arousal", e.arousal}});
  j["emotions"] = emotions;
  nlohmann::json gestures = nlohmann::json::array();
  for (const ProtocolGesture& g : p.gestures)
    gestures.push_back(
        {{"name", g.name}, {"description", g.description}, {"performed", g.performed}});
  j["gestures"] = gestures;
  if (p.survey)
    j["survey"] = {{"min", p.scaleMin},
                   {"max", p.scaleMax},
                   {"low_label", p.scaleLowLabel},
                   {"high_label", p.scaleHighLabel}};
  else
    j["survey"] = false;
  switch (p.rule) {
    case PerformRule::Threshold:
      j["perform"] = {{"rule", "threshold"}, {"threshold", p.threshold}};
      break;
    case PerformRule::List:
      j["perform"] = {{"rule", "list"}, {"gestures", p.performList}};
      break;
    case PerformRule::FreeTouch:
      j["perform"] = {{"rule", "free"}};
      break;
  }
  j["repetitions"] = p.repetitions;
  j["trial_seconds"] = p.trialSeconds;
  j["rest_seconds"] = p.restSeconds;
  j["shuffle_emotions"] = p.shuffleEmotions;
  j["shuffle_gestures"] = p.shuffleGestures;
  j["seed"] = p.seed;
  nlohmann::json s = {{"layout", p.sensors.layout},
                      {"accelerometer", p.sensors.accelerometer},
                      {"sample_rate", p.sensors.sampleRate},
                      {"full_scale", p.sensors.fullScale}};
  if (p.sensors.layout == "grid")
    s["grid"] = {p.sensors.gridRows, p.sensors.gridCols};
  else
    s["channels"] = p.sensors.channels;
  j["sensors"] = s;
  return j.dump(2) + "\n";
}

SensorLayout layoutFor(const ProtocolSensors& s) {
  SensorLayout layout;
  if (s.layout == "haptic-creature") {
    SimulatorOptions o;
    o.sensorCount = s.channels;
    layout = simulatedLayout(o);
  } else {
    for (int c = 0; c < s.channels; ++c) {
      PressureChannel ch;
      if (s.layout == "grid") {
        const int r = c / s.gridCols, k = c % s.gridCols;
        ch.name = "r" + std::to_string(r + 1) + "c" + std::to_string(k + 1);
        ch.region = "grid";
        ch.position = Eigen::Vector3f(float(k), float(r), 0.f);
      } else {
        ch.name = "ch" + std::to_string(c + 1);
        ch.region = "sensor";
        ch.position = Eigen::Vector3f(float(c), 0.f, 0.f);
      }
      layout.pressure.push_back(ch);
    }
    layout.gridRows = s.gridRows;
    layout.gridCols = s.gridCols;
  }
  layout.hasAccelerometer = s.accelerometer;
  layout.pressureFullScale = s.fullScale;
  return layout;
}

}  // namespace ta::io
