#pragma once
// Settings and view state kept between runs of the app: a small JSON file,
// $XDG_CONFIG_HOME/touchaffect/gui.json (or ~/.config/...), written atomically on exit. A file
// that cannot be read is reported and ignored (the app starts with its defaults); values out of
// range are clamped to the ranges the command line accepts.
#include <optional>
#include <string>
#include <vector>

namespace ta::app {

struct GuiSettings {
  std::string tab;  // fsr_map, confusion, losses, fusion, all, live
  double alpha = 0.7;
  int trees = 500, mtry = 0, folds = 10;
  bool individual = true;
  std::string lossKey = "LD";
  int width = 1280, height = 800;
  std::vector<std::string> recentStudies;  // most recent first, at most 8
  int participantFilter = -1, emotionFilter = -1, gestureFilter = -1;
};

// The file the settings live in; empty when neither XDG_CONFIG_HOME nor HOME is set.
std::string settingsPath();
// Reads `path`; nullopt when it does not exist. Throws ta::InputError naming the file and the
// field when it is not a settings file.
std::optional<GuiSettings> readSettings(const std::string& path);
// Writes atomically (creating the folder).
void writeSettings(const std::string& path, const GuiSettings& settings);
// Puts `study` first in the recent list (once), keeping at most 8.
void rememberStudy(GuiSettings& settings, const std::string& study);

}  // namespace ta::app
