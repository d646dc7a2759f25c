#include "app/gui/settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace ta::app {
namespace {

using nlohmann::json;

template <class T>
void readField(const json& j, const std::string& path, const char* key, T& out) {
  if (!j.contains(key)) return;
  try {
    out = j.at(key).get<T>();
  } catch (const json::exception&) {
    throw InputError(path, std::string("field '") + key + "' has the wrong type");
  }
}

}  // namespace

std::string settingsPath() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path base;
  if (xdg && *xdg)
    base = xdg;
  else if (home && *home)
    base = std::filesystem::path(home) / ".config";
  else
    return {};
  return (base / "touchaffect" / "gui.json").string();
}

std::optional<GuiSettings> readSettings(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::exists(path, ec)) return std::nullopt;
  const std::string text = io::readFile(path, 1 << 20, "settings file");
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(path, "not a settings file (expected a JSON object)");
  GuiSettings s;
  readField(j, path, "tab", s.tab);
  readField(j, path, "alpha", s.alpha);
  readField(j, path, "trees", s.trees);
  readField(j, path, "mtry", s.mtry);
  readField(j, path, "folds", s.folds);
  readField(j, path, "individual", s.individual);
  readField(j, path, "loss", s.lossKey);
  readField(j, path, "width", s.width);
  readField(j, path, "height", s.height);
  readField(j, path, "recent_studies", s.recentStudies);
  readField(j, path, "participant_filter", s.participantFilter);
  readField(j, path, "emotion_filter", s.emotionFilter);
  readField(j, path, "gesture_filter", s.gestureFilter);
  s.alpha = std::isfinite(s.alpha) ? std::clamp(s.alpha, 0.0, 1.0) : 0.7;
  s.trees = std::clamp(s.trees, 1, 5000);
  s.mtry = std::clamp(s.mtry, 0, 1000);
  s.folds = std::clamp(s.folds, 2, 20);
  s.width = std::clamp(s.width, 320, 8192);
  s.height = std::clamp(s.height, 240, 8192);
  if (s.recentStudies.size() > 8) s.recentStudies.resize(8);
  return s;
}

void writeSettings(const std::string& path, const GuiSettings& s) {
  if (path.empty()) return;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  const json j = {{"tab", s.tab},
                  {"alpha", s.alpha},
                  {"trees", s.trees},
                  {"mtry", s.mtry},
                  {"folds", s.folds},
                  {"individual", s.individual},
                  {"loss", s.lossKey},
                  {"width", s.width},
                  {"height", s.height},
                  {"recent_studies", s.recentStudies},
                  {"participant_filter", s.participantFilter},
                  {"emotion_filter", s.emotionFilter},
                  {"gesture_filter", s.gestureFilter}};
  io::writeFileAtomically(path, j.dump(2) + "\n");
}

void rememberStudy(GuiSettings& settings, const std::string& study) {
  if (study.empty()) return;
  auto& r = settings.recentStudies;
  r.erase(std::remove(r.begin(), r.end(), study), r.end());
  r.insert(r.begin(), study);
  if (r.size() > 8) r.resize(8);
}

}  // namespace ta::app
