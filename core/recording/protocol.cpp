#include "core/recording/protocol.hpp"

#include <algorithm>
#include <cctype>

namespace ta {
namespace {

// True when the emotions are the nine of the affect grid, in e1..e9 order.
bool onAffectGrid(const std::vector<Emotion>& emotions) {
  const std::vector<Emotion> grid = affectGridEmotions();
  if (emotions.size() != grid.size()) return false;
  for (size_t i = 0; i < grid.size(); ++i)
    if (emotions[i].code != grid[i].code || emotions[i].valence != grid[i].valence ||
        emotions[i].arousal != grid[i].arousal)
      return false;
  return true;
}

}  // namespace

bool sameGestureName(const std::string& a, const std::string& b) {
  return equalsIgnoreCase(a, b);
}

std::vector<std::string> Protocol::performedGestures() const {
  std::vector<std::string> names;
  for (const ProtocolGesture& g : gestures)
    if (g.performed) names.push_back(g.name);
  return names;
}

std::vector<std::string> Protocol::surveyGestureNames() const {
  std::vector<std::string> names;
  for (const ProtocolGesture& g : gestures)
    names.push_back(g.name);
  return names;
}

int Protocol::performedIndex(const std::string& gestureName) const {
  int index = 0;
  for (const ProtocolGesture& g : gestures) {
    if (!g.performed) continue;
    if (sameGestureName(g.name, gestureName)) return index;
    ++index;
  }
  return -1;
}

Study emptyStudyFor(const Protocol& protocol, const SensorLayout& layout) {
  Study s;
  s.name = protocol.name;
  s.description = "recorded with protocol '" + protocol.name + "'";
  s.layout = layout;
  for (const ProtocolEmotion& e : protocol.emotions)
    s.emotions.push_back({e.name, e.code, e.valence, e.arousal});
  s.emotionsOnAffectGrid = onAffectGrid(s.emotions);
  s.gestures = protocol.performedGestures();
  s.nominalSampleRate = protocol.sensors.sampleRate;
  if (protocol.survey)
    s.survey.resize(0, int(protocol.emotions.size()), protocol.surveyGestureNames());
  return s;
}

uint64_t participantSeed(const Protocol& protocol, const std::string& participantId) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : participantId) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return protocol.seed ^ h;
}

}  // namespace ta
