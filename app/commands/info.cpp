// `touchaffect info [STUDY] [--json]`: what a study holds (participants, trials per emotion and
// gesture, durations, sensors, survey coverage). Without STUDY: the simulated default study.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/cli/command.hpp"
#include "app/cli/study_source.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

struct RateRange {
  double min = 0, max = 0;
};

RateRange rateRange(const Study& study) {
  RateRange r;
  for (size_t i = 0; i < study.trials.size(); ++i) {
    const double x = study.trials[i].sampleRate;
    r.min = i ? std::min(r.min, x) : x;
    r.max = i ? std::max(r.max, x) : x;
  }
  return r;
}

// Region -> channel count, in first-seen order.
std::vector<std::pair<std::string, int>> regionCounts(const SensorLayout& layout) {
  std::vector<std::pair<std::string, int>> out;
  for (const PressureChannel& ch : layout.pressure) {
    auto it =
        std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == ch.region; });
    if (it == out.end())
      out.emplace_back(ch.region, 1);
    else
      ++it->second;
  }
  return out;
}

nlohmann::json infoJson(const Study& study, const std::string& source) {
  const StudySummary s = summarize(study);
  const RateRange rates = rateRange(study);
  nlohmann::json j;
  j["source"] = source;
  j["name"] = study.name;
  j["description"] = study.description;
  j["participants"] = s.participants;
  j["trials"] = s.trials;
  int64_t samples = 0;
  for (const Trial& t : study.trials)
    samples += t.samples();
  j["samples"] = samples;
  j["duration_s"] = {{"mean", s.meanDuration},
                     {"sd", s.sdDuration},
                     {"min", s.minDuration},
                     {"max", s.maxDuration}};
  j["sample_rate_hz"] = {
      {"nominal", study.nominalSampleRate}, {"min", rates.min}, {"max", rates.max}};
  nlohmann::json emotions = nlohmann::json::array();
  for (size_t e = 0; e < study.emotions.size(); ++e)
    emotions.push_back({{"code", study.emotions[e].code},
                        {"name", study.emotions[e].name},
                        {"valence", study.emotions[e].valence},
                        {"arousal", study.emotions[e].arousal},
                        {"trials", s.trialsPerEmotion[e]}});
  j["emotions_on_affect_grid"] = study.emotionsOnAffectGrid;
  j["trials_per_emotion"] = emotions;
  nlohmann::json gestures = nlohmann::json::array();
  for (size_t g = 0; g < study.gestures.size(); ++g)
    gestures.push_back({{"name", study.gestures[g]}, {"trials", s.trialsPerGesture[g]}});
  j["trials_per_gesture"] = gestures;
  nlohmann::json regions = nlohmann::json::object();
  for (const auto& [region, n] : regionCounts(study.layout))
    regions[region] = n;
  j["sensors"] = {{"pressure_channels", s.channels},
                  {"regions", regions},
                  {"grid_rows", study.layout.gridRows},
                  {"grid_cols", study.layout.gridCols},
                  {"accelerometer", s.accelerometer}};
  const Survey& sv = study.survey;
  j["survey"] = {{"participants", sv.participants},
                 {"emotions", sv.emotions},
                 {"gestures", sv.gestures.size()},
                 {"cells", s.surveyCells},
                 {"rated", s.surveyRatings},
                 {"coverage", s.surveyCells ? double(s.surveyRatings) / s.surveyCells : 0.0}};
  return j;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void printRow(const std::string& label, const std::string& value) {
  std::printf("%-14s %s\n", label.c_str(), value.c_str());
}

void printInfo(const Study& study, const std::string& source) {
  const StudySummary s = summarize(study);
  const RateRange rates = rateRange(study);
  printRow("Study", study.name.empty() ? "(unnamed)" : study.name);
  printRow("Source", source);
  if (!study.description.empty()) printRow("Description", study.description);
  printRow("Participants", std::to_string(s.participants));
  printRow("Trials", std::to_string(s.trials));
  printRow("Duration", "mean " + fmt("%.2f", s.meanDuration) + " s, sd " +
                           fmt("%.2f", s.sdDuration) + " s, min " + fmt("%.2f", s.minDuration) +
                           " s, max " + fmt("%.2f", s.maxDuration) + " s");
  std::string rate = fmt("%.4g", study.nominalSampleRate) + " Hz";
  if (rates.max > rates.min)
    rate += " (trials " + fmt("%.4g", rates.min) + ".." + fmt("%.4g", rates.max) + " Hz)";
  printRow("Sample rate", rate);
  std::string sensors = std::to_string(s.channels) + " pressure channels";
  if (study.layout.isGrid())
    sensors += " (" + std::to_string(study.layout.gridRows) + "x" +
               std::to_string(study.layout.gridCols) + " grid)";
  printRow("Sensors", sensors);
  std::string regions;
  for (const auto& [region, n] : regionCounts(study.layout))
    regions += (regions.empty() ? "" : ", ") + (region.empty() ? "(none)" : region) + " " +
               std::to_string(n);
  printRow("Regions", regions);
  printRow("Accelerometer", s.accelerometer ? "yes (3-axis)" : "no");
  const Survey& sv = study.survey;
  if (sv.empty()) {
    printRow("Survey", "none");
  } else {
    printRow("Survey",
             std::to_string(sv.participants) + " participants x " + std::to_string(sv.emotions) +
                 " emotions x " + std::to_string(sv.gestures.size()) + " gestures, " +
                 std::to_string(s.surveyRatings) + " of " + std::to_string(s.surveyCells) +
                 " rated (" + fmt("%.1f", 100.0 * s.surveyRatings / std::max(1, s.surveyCells)) +
                 "%)");
  }

  auto table = [&](const char* title, const std::vector<std::string>& labels,
                   const std::vector<int>& counts) {
    if (labels.empty()) return;
    size_t width = 0;
    for (const auto& l : labels)
      width = std::max(width, l.size());
    std::printf("\n%s\n", title);
    for (size_t i = 0; i < labels.size(); ++i)
      std::printf("  %-*s %6d  %5.1f%%\n", int(width), labels[i].c_str(), counts[i],
                  s.trials ? 100.0 * counts[i] / s.trials : 0.0);
  };
  std::vector<std::string> emotionLabels;
  for (const Emotion& e : study.emotions)
    emotionLabels.push_back(e.code == e.name ? e.name : e.code + " " + e.name);
  table("Trials per emotion", emotionLabels, s.trialsPerEmotion);
  table("Trials per gesture", study.gestures, s.trialsPerGesture);
}

CommandRegistration infoReg{
    {"info", "Summarize a study: participants, trials per emotion and gesture, durations, sensors",
     [](CLI::App& sub) {
       auto path = std::make_shared<std::string>();
       auto json = std::make_shared<bool>(false);
       sub.add_option("study", *path,
                      "Study file (.h5), manifest CSV or study folder (default: simulated study)");
       sub.add_flag("--json", *json, "Print JSON instead of a table");
       sub.callback([path, json] {
         const Study study = path->empty() ? openStudyOrDefault("") : io::openStudy(*path);
         const std::string source = path->empty() ? "simulated default study" : *path;
         if (*json)
           std::cout << infoJson(study, source).dump(2) << "\n";
         else
           printInfo(study, source);
       });
     },
     25}};

}  // namespace
}  // namespace ta::app
