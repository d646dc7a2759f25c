#include "views/fsr_map_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

#include "core/features/features.hpp"
#include "views/chart.hpp"
#include "views/glossary.hpp"
#include "views/heatmap.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

const char* labelOf(const std::vector<std::string>& names, int i, const char* none = "-") {
  return i >= 0 && i < int(names.size()) ? names[i].c_str() : none;
}
std::string emotionName(const Study& s, int e) {
  return e >= 0 && e < int(s.emotions.size()) ? s.emotions[e].name : "-";
}

// A filter combo: -1 = all.
bool filterCombo(const char* label, int* value, const std::vector<std::string>& items,
                 float width) {
  bool changed = false;
  ImGui::SetNextItemWidth(width);
  if (ImGui::BeginCombo(label, *value < 0 ? "all" : items[*value].c_str())) {
    if (ImGui::Selectable("all", *value < 0)) *value = -1, changed = true;
    for (int i = 0; i < int(items.size()); ++i)
      if (ImGui::Selectable(items[i].c_str(), *value == i)) *value = i, changed = true;
    ImGui::EndCombo();
  }
  return changed;
}

}  // namespace

void FsrMapView::refreshCaches(const ViewContext& ctx) {
  const Study& study = *ctx.study;
  if (cachedStudy_ != &study) {
    cachedStudy_ = &study;
    cachedTrial_ = -1;
    // Filters of another study (or restored from the settings) that this one does not have.
    if (participantFilter_ >= int(study.participants.size())) participantFilter_ = -1;
    if (emotionFilter_ >= int(study.emotions.size())) emotionFilter_ = -1;
    if (gestureFilter_ >= int(study.gestures.size())) gestureFilter_ = -1;
    collectConditions(study);
    sampleOfTrial_.clear();  // re-mapped below
    const int c = study.layout.channelCount();
    layoutX_.assign(c, 0);
    layoutY_.assign(c, 0);
    float minx = 1e30f, maxx = -1e30f, miny = 1e30f, maxy = -1e30f;
    for (int i = 0; i < c; ++i) {
      layoutX_[i] = study.layout.pressure[i].position.x();
      layoutY_[i] = study.layout.pressure[i].position.y();
      minx = std::min(minx, layoutX_[i]), maxx = std::max(maxx, layoutX_[i]);
      miny = std::min(miny, layoutY_[i]), maxy = std::max(maxy, layoutY_[i]);
    }
    // Positions all on one point (a study without a layout file): lay the channels out on a
    // near-square grid so the map still shows something truthful about the readings.
    if (c > 1 && (maxx - minx) < 1e-6f && (maxy - miny) < 1e-6f) {
      const int cols = int(std::ceil(std::sqrt(double(c))));
      for (int i = 0; i < c; ++i) {
        layoutX_[i] = 0.05f * float(i % cols);
        layoutY_[i] = -0.05f * float(i / cols);
      }
    }
  }
  if (cachedAnalysis_ != ctx.analysis || sampleOfTrial_.size() != study.trials.size()) {
    cachedAnalysis_ = ctx.analysis;  // held, so a new snapshot never reuses its address
    sampleOfTrial_.assign(study.trials.size(), -1);
    if (ctx.analysis)
      for (size_t k = 0; k < ctx.analysis->sampleTrial.size(); ++k) {
        const int t = ctx.analysis->sampleTrial[k];
        if (t >= 0 && t < int(sampleOfTrial_.size())) sampleOfTrial_[t] = int(k);
      }
  }
  const int trial = ctx.ui->playback.trial;
  if (trial != cachedTrial_ && trial >= 0 && trial < int(study.trials.size())) {
    cachedTrial_ = trial;
    const Trial& t = study.trials[trial];
    top3_ = t.pressure.rows() > 0 && t.pressure.cols() > 0 ? topVarianceChannels(t, 3)
                                                           : std::vector<int>{};
    trialPeak_ = t.pressure.size() > 0 ? t.pressure.maxCoeff() : 0.0f;
  }
}

void FsrMapView::draw(const ViewContext& ctx) {
  if (!ctx.study) {
    drawMessage("No study loaded", ctx.studyError);
    return;
  }
  const Study& study = *ctx.study;
  if (study.trials.empty() || study.layout.channelCount() == 0) {
    drawMessage("Empty study", "The study has no trials or no pressure channels to show.");
    return;
  }
  refreshCaches(ctx);
  if (ctx.ui && ctx.ui->participant != chosenParticipant_) {  // chosen in the Features view
    chosenParticipant_ = ctx.ui->participant;
    participantFilter_ = chosenParticipant_;
  }
  if (ctx.ui && ctx.ui->trialSet != adoptedSet_) {  // a confused pair's trials: shown whole
    adoptedSet_ = ctx.ui->trialSet;
    if (!adoptedSet_.empty()) {
      participantFilter_ = emotionFilter_ = gestureFilter_ = -1;
      std::fill(conditionFilter_.begin(), conditionFilter_.end(), -1);
      onlyErrors_ = false;
    }
  }
  filtered_ = filteredTrials(ctx);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  // Narrow (the dashboard's quarter, a small window): the browser opens from a button above the
  // map instead of beside it.
  browserInline_ = avail.x >= 680 * ctx.scale;
  if (browserInline_) {
    const float browserWidth = std::clamp(avail.x * 0.38f, 250.0f * ctx.scale, 430.0f * ctx.scale);
    ImGui::BeginChild("browser", ImVec2(browserWidth, avail.y), true);
    drawBrowser(ctx, browserWidth);
    ImGui::EndChild();
    ImGui::SameLine();
  }
  ImGui::BeginChild("map", ImVec2(0, avail.y), true, ImGuiWindowFlags_NoScrollbar);
  const ImVec2 inner = ImGui::GetContentRegionAvail();
  drawMap(ctx, ImVec2(inner.x, inner.y * 0.62f));
  drawTraces(ctx, ImGui::GetContentRegionAvail());
  ImGui::EndChild();
}

namespace {
// The trial before (direction < 0) or after the current one among `rows`; -1 when none.
int stepWithin(const std::vector<int>& rows, int current, int direction) {
  if (rows.empty()) return -1;
  if (direction > 0) {
    const auto next = std::upper_bound(rows.begin(), rows.end(), current);
    return next == rows.end() ? -1 : *next;
  }
  const auto at = std::lower_bound(rows.begin(), rows.end(), current);
  return at == rows.begin() ? -1 : *(at - 1);
}
}  // namespace

int FsrMapView::neighbour(int trial, int direction) const {
  return stepWithin(filtered_, trial, direction);
}

// The browser's table shows this many condition columns; its filters offer every one.
constexpr size_t kMaxConditionColumns = 3;

// The trials' condition columns (substrate, cover, ...) and their values, for the browser's
// filters (every column, whatever a manifest or a recording added) and its table (the first
// kMaxConditionColumns), the keys in the order they first appear.
void FsrMapView::collectConditions(const Study& study) {
  conditionKeys_.clear();
  conditionValues_.clear();
  for (const Trial& t : study.trials)
    for (const auto& [key, value] : t.conditions) {
      if (key == "challenge_split") continue;  // the CV mode's split, not a condition
      auto it = std::find(conditionKeys_.begin(), conditionKeys_.end(), key);
      if (it == conditionKeys_.end()) {
        conditionKeys_.push_back(key);
        conditionValues_.emplace_back();
        it = conditionKeys_.end() - 1;
      }
      auto& values = conditionValues_[size_t(it - conditionKeys_.begin())];
      if (std::find(values.begin(), values.end(), value) == values.end()) values.push_back(value);
    }
  for (auto& v : conditionValues_)
    std::sort(v.begin(), v.end());
  conditionFilter_.assign(conditionKeys_.size(), -1);
}

std::string FsrMapView::conditionOf(const Trial& trial, size_t key) const {
  auto it = trial.conditions.find(conditionKeys_[key]);
  return it == trial.conditions.end() ? "-" : it->second;
}

std::vector<int> FsrMapView::filteredTrials(const ViewContext& ctx) const {
  const Study& study = *ctx.study;
  const Analysis* a = ctx.analysis.get();
  const bool haveAffect = a && a->affectPooled;
  std::vector<int> rows;
  const std::vector<int>* set = ctx.ui && !ctx.ui->trialSet.empty() ? &ctx.ui->trialSet : nullptr;
  for (int t = 0; t < int(study.trials.size()); ++t) {
    const Trial& tr = study.trials[t];
    if (set && !std::binary_search(set->begin(), set->end(), t)) continue;
    if (participantFilter_ >= 0 && tr.participant != participantFilter_) continue;
    if (emotionFilter_ >= 0 && tr.emotion != emotionFilter_) continue;
    if (gestureFilter_ >= 0 && tr.gesture != gestureFilter_) continue;
    bool conditionsMatch = true;
    for (size_t c = 0; c < conditionFilter_.size() && c < conditionKeys_.size(); ++c)
      if (conditionFilter_[c] >= 0 &&
          conditionOf(tr, c) != conditionValues_[c][size_t(conditionFilter_[c])])
        conditionsMatch = false;
    if (!conditionsMatch) continue;
    if (onlyErrors_ && a) {
      const int k = t < int(sampleOfTrial_.size()) ? sampleOfTrial_[t] : -1;
      const bool wrong = k >= 0 && ((haveAffect && a->affectPooled->decided[k] >= 0 &&
                                     a->affectPooled->decided[k] != a->affectPooled->truth[k]));
      if (!wrong) continue;
    }
    rows.push_back(t);
  }
  return rows;
}

// The browser in a popup, where the tab is too narrow to show it beside the map.
void FsrMapView::drawBrowserButton(const ViewContext& ctx) {
  char label[64];
  std::snprintf(label, sizeof label, "Trials (%zu of %zu)...", filtered_.size(),
                ctx.study->trials.size());
  if (ImGui::Button(label)) ImGui::OpenPopup("trial browser");
  noteMessage(label);
  explainLastItem(
      "The trial browser: filters and the forest's predictions (beside the map in a "
      "wider window).");
  ImGui::SameLine();
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowSize(ImVec2(std::min(display.x * 0.9f, 520 * ctx.scale), display.y * 0.7f));
  if (ImGui::BeginPopup("trial browser")) {
    drawBrowser(ctx, ImGui::GetContentRegionAvail().x);
    ImGui::EndPopup();
  }
}

void FsrMapView::drawBrowser(const ViewContext& ctx, float width) {
  const Study& study = *ctx.study;
  const Analysis* a = ctx.analysis.get();
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Trials");
  ImGui::PopFont();
  std::vector<std::string> emotionNames;
  for (const Emotion& e : study.emotions)
    emotionNames.push_back(e.name);
  const float comboWidth = ImGui::GetContentRegionAvail().x - 80 * ctx.scale;
  if (ctx.ui && !ctx.ui->trialSet.empty()) {
    const std::string only =
        "Only " + ctx.ui->trialSetName + ": " + std::to_string(ctx.ui->trialSet.size()) + " trials";
    ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::recogniser));
    ImGui::TextWrapped("%s", only.c_str());
    ImGui::PopStyleColor();
    noteMessage(only);
    if (ImGui::SmallButton("Show all trials") && ctx.commands)
      ctx.commands->push(ShowTrialsCommand{});
  }
  filterCombo("participant", &participantFilter_, study.participants, comboWidth);
  if (!emotionNames.empty()) filterCombo("emotion", &emotionFilter_, emotionNames, comboWidth);
  if (!study.gestures.empty()) filterCombo("gesture", &gestureFilter_, study.gestures, comboWidth);
  for (size_t c = 0; c < conditionKeys_.size(); ++c)
    filterCombo(conditionKeys_[c].c_str(), &conditionFilter_[c], conditionValues_[c], comboWidth);
  const bool haveEmotions = !study.emotions.empty();
  const bool haveAffect = a && a->affectPooled;
  const bool haveGesture = a && a->gesturePooled;
  if (a) ImGui::Checkbox("misclassified only", &onlyErrors_);
  const std::vector<int> rows = filteredTrials(ctx);
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::Text("%zu of %zu trials%s", rows.size(), study.trials.size(),
              a ? "; predictions are out-of-fold" : "");
  noteMessage(std::to_string(rows.size()) + " of " + std::to_string(study.trials.size()) +
              " trials");
  ImGui::PopStyleColor();

  // Only the columns the study has: no emotion column in a gesture-only study (HAART), one
  // column per condition.
  const size_t conditionColumns = std::min(conditionKeys_.size(), kMaxConditionColumns);
  const int columns = 2 + (haveEmotions ? 1 : 0) + int(conditionColumns) + (haveAffect ? 1 : 0) +
                      (haveGesture ? 1 : 0);
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingStretchProp;
  // The small font: five columns of names fit the browser's width at 1280x800.
  ImGui::PushFont(fonts().small);
  const bool table =
      ImGui::BeginTable("trials", columns, flags, ImVec2(0, ImGui::GetContentRegionAvail().y));
  if (table) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("who", ImGuiTableColumnFlags_WidthStretch, 0.6f);
    if (haveEmotions) ImGui::TableSetupColumn("emotion", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    ImGui::TableSetupColumn("gesture", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    for (size_t c = 0; c < conditionColumns; ++c)
      ImGui::TableSetupColumn(conditionKeys_[c].c_str(), ImGuiTableColumnFlags_WidthStretch, 0.8f);
    if (haveAffect) ImGui::TableSetupColumn("RF emotion", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    if (haveGesture)
      ImGui::TableSetupColumn("RF gesture", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    ImGui::TableHeadersRow();
    ImGuiListClipper clipper;
    clipper.Begin(int(rows.size()));
    // Keep the selected trial visible when it changes from elsewhere (prev/next, tests).
    while (clipper.Step()) {
      for (int r = clipper.DisplayStart; r < clipper.DisplayEnd; ++r) {
        const int t = rows[r];
        const Trial& tr = study.trials[t];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::PushID(t);
        const bool selected = t == ctx.ui->playback.trial;
        if (ImGui::Selectable(labelOf(study.participants, tr.participant), selected,
                              ImGuiSelectableFlags_SpanAllColumns) &&
            !selected)
          ctx.commands->push(SelectTrialCommand{t});
        ImGui::PopID();
        if (haveEmotions) {
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(emotionName(study, tr.emotion).c_str());
        }
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(labelOf(study.gestures, tr.gesture));
        for (size_t c = 0; c < conditionColumns; ++c) {
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(conditionOf(tr, c).c_str());
        }
        const int k = sampleOfTrial_[t];
        auto prediction = [&](const CvResult& cv, const std::vector<std::string>& names) {
          ImGui::TableNextColumn();
          if (k < 0 || cv.decided[k] < 0) {
            ImGui::TextDisabled("not tested");
            return;
          }
          const bool right = cv.decided[k] == cv.truth[k];
          ImGui::PushStyleColor(ImGuiCol_Text, right ? ImVec4(0.10f, 0.50f, 0.18f, 1)
                                                     : ImVec4(0.78f, 0.15f, 0.12f, 1));
          ImGui::TextUnformatted(labelOf(names, cv.decided[k]));
          ImGui::PopStyleColor();
        };
        if (haveAffect) {
          std::vector<std::string> names;
          for (const Emotion& e : a->emotions)
            names.push_back(e.name);
          prediction(*a->affectPooled, names);
        }
        if (haveGesture) prediction(*a->gesturePooled, a->gestureLabels);
      }
    }
    ImGui::EndTable();
  }
  ImGui::PopFont();
  (void)width;
}

namespace {

// "P01  -  happy  -  STROKE  -  substrate foam, cover fur  -  4.2 s at 54 Hz": the parts the
// study has (no emotion in a gesture-only study), every condition named.
std::string trialCaption(const Study& study, const Trial& trial) {
  std::vector<std::string> parts{labelOf(study.participants, trial.participant)};
  if (!study.emotions.empty()) parts.push_back(emotionName(study, trial.emotion));
  if (!study.gestures.empty()) parts.push_back(labelOf(study.gestures, trial.gesture));
  std::string conditions;
  for (const auto& [key, value] : trial.conditions)
    if (key != "challenge_split")
      conditions += (conditions.empty() ? "" : ", ") + key + " " + value;
  if (!conditions.empty()) parts.push_back(conditions);
  char timing[48];
  std::snprintf(timing, sizeof timing, "%.1f s at %.0f Hz", trial.duration(), trial.sampleRate);
  parts.push_back(timing);
  std::string out;
  for (const std::string& p : parts)
    out += (out.empty() ? "" : "  -  ") + p;
  return out;
}

// Header: which trial, what the forest said about it.
void drawTrialHeader(const ViewContext& ctx, const Trial& trial, int trialIndex,
                     const std::vector<int>& sampleOfTrial) {
  const Study& study = *ctx.study;
  ImGui::PushFont(fonts().title);
  ImGui::Text("%s", trial.id.c_str());
  ImGui::PopFont();
  ImGui::SameLine();
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  const std::string caption = trialCaption(study, trial);
  ImGui::TextUnformatted(caption.c_str());
  noteMessage(caption);
  ImGui::PopStyleColor();
  if (const Analysis* a = ctx.analysis.get()) {
    const int k = sampleOfTrial.empty() ? -1 : sampleOfTrial[trialIndex];
    const bool hasAffect = k >= 0 && a->affectPooled && a->affectPooled->decided[k] >= 0;
    // Gesture-only studies (HAART) have a gesture recogniser and no affect recogniser.
    const bool hasGesture = k >= 0 && a->gesturePooled && a->gesturePooled->decided[k] >= 0;
    if (hasAffect) {
      const CvResult& cv = *a->affectPooled;
      const int d = cv.decided[k];
      ImGui::Text("Forest (out-of-fold): %s, p = %.2f", a->emotions[d].name.c_str(),
                  cv.probabilities(k, d));
      if (hasGesture) ImGui::SameLine();
    }
    if (hasGesture) {
      const int g = a->gesturePooled->decided[k];
      ImGui::Text("%sgesture %s, p = %.2f",
                  hasAffect ? "  " : "Forest (out-of-fold): ", a->gestureLabels[g].c_str(),
                  a->gesturePooled->probabilities(k, g));
    }
    if (!hasAffect && !hasGesture) ImGui::TextDisabled("This trial was not part of the analysis.");
  } else {
    ImGui::TextDisabled("Predictions appear when training finishes.");
  }
}

// Transport: play/pause, scrub, speed, previous/next trial.
// Previous/next step through the browser's filtered trials (`rows`, ascending), also when the
// trial shown is outside the filter.
void drawTransport(const ViewContext& ctx, const std::vector<int>& rows, int trialIndex,
                   double time, double duration) {
  const PlaybackState& pb = ctx.ui->playback;
  if (ImGui::Button(pb.playing ? "Pause" : "Play", ImVec2(64 * ctx.scale, 0)))
    ctx.commands->push(SetPlayingCommand{!pb.playing});
  explainLastItem("Play or pause the trial (Space).");
  ImGui::SameLine();
  const int prev = stepWithin(rows, trialIndex, -1), next = stepWithin(rows, trialIndex, +1);
  ImGui::BeginDisabled(prev < 0);
  if (ImGui::ArrowButton("prev", ImGuiDir_Left)) ctx.commands->push(SelectTrialCommand{prev});
  ImGui::EndDisabled();
  explainLastItem("The previous trial in the browser's filter (Left).");
  ImGui::SameLine();
  ImGui::BeginDisabled(next < 0);
  if (ImGui::ArrowButton("next", ImGuiDir_Right)) ctx.commands->push(SelectTrialCommand{next});
  ImGui::EndDisabled();
  explainLastItem("The next trial in the browser's filter (Right).");
  ImGui::SameLine();
  float t = float(time);
  ImGui::SetNextItemWidth(std::max(80.0f, ImGui::GetContentRegionAvail().x - 150 * ctx.scale));
  if (ImGui::SliderFloat("##time", &t, 0.0f, float(duration), "%.2f s"))
    ctx.commands->push(SetTimeCommand{double(t)});
  ImGui::SameLine();
  static const float speeds[] = {0.25f, 0.5f, 1.0f, 2.0f, 4.0f};
  char speedLabel[16];
  std::snprintf(speedLabel, sizeof speedLabel, "%gx", pb.speed);
  ImGui::SetNextItemWidth(80 * ctx.scale);
  if (ImGui::BeginCombo("speed", speedLabel)) {
    for (float s : speeds) {
      char l[16];
      std::snprintf(l, sizeof l, "%gx", s);
      if (ImGui::Selectable(l, s == pb.speed)) ctx.commands->push(SetSpeedCommand{s});
    }
    ImGui::EndCombo();
  }
}

// Where the body sits on screen: the sensors' extent plus a margin, scaled to fit the area
// beside the colour bar.
struct MapFrame {
  float minx = 1e30f, maxx = -1e30f, miny = 1e30f, maxy = -1e30f;  // the sensors' extent
  float spacing = 0.03f;  // typical sensor distance -> Gaussian radius and body margin
  float margin = 0;
  float bx0 = 0, bx1 = 0, by0 = 0, by1 = 0;  // the body's box, metres
  float pxPerMetre = 1;
  int texW = 8, texH = 8;
  ImVec2 imgMin;

  ImVec2 toScreen(float x, float y) const {
    return ImVec2(imgMin.x + (x - bx0) * pxPerMetre, imgMin.y + (by1 - y) * pxPerMetre);
  }
};

MapFrame mapFrame(const std::vector<float>& xs, const std::vector<float>& ys,
                  const SensorLayout& layout, ImVec2 origin, ImVec2 area, float scale) {
  const int channels = layout.channelCount();
  MapFrame m;
  for (int i = 0; i < channels; ++i) {
    m.minx = std::min(m.minx, xs[i]), m.maxx = std::max(m.maxx, xs[i]);
    m.miny = std::min(m.miny, ys[i]), m.maxy = std::max(m.maxy, ys[i]);
  }
  const bool grid = layout.isGrid();
  if (grid && layout.gridCols > 1) {
    m.spacing = (m.maxx - m.minx) / float(layout.gridCols - 1);
  } else if (channels > 1) {
    std::vector<float> nearest(channels, 1e30f);
    for (int i = 0; i < channels; ++i)
      for (int j = 0; j < channels; ++j)
        if (i != j) nearest[i] = std::min(nearest[i], std::hypot(xs[i] - xs[j], ys[i] - ys[j]));
    std::nth_element(nearest.begin(), nearest.begin() + channels / 2, nearest.end());
    m.spacing = std::max(1e-3f, nearest[channels / 2]);
  }
  if (m.maxx - m.minx < m.spacing) m.minx -= m.spacing, m.maxx += m.spacing;
  if (m.maxy - m.miny < m.spacing) m.miny -= m.spacing, m.maxy += m.spacing;
  m.margin = grid ? m.spacing * 0.5f : m.spacing * 1.6f;
  m.bx0 = m.minx - m.margin, m.bx1 = m.maxx + m.margin, m.by0 = m.miny - m.margin,
  m.by1 = m.maxy + m.margin;
  const float legendWidth = 70 * scale;
  const float availW = std::max(40.0f, area.x - legendWidth), availH = area.y - 6 * scale;
  m.pxPerMetre = std::min(availW / (m.bx1 - m.bx0), availH / (m.by1 - m.by0));
  m.texW = std::max(8, int((m.bx1 - m.bx0) * m.pxPerMetre));
  m.texH = std::max(8, int((m.by1 - m.by0) * m.pxPerMetre));
  m.imgMin = ImVec2(std::floor(origin.x + (availW - float(m.texW)) / 2), origin.y);
  return m;
}

// At the on-screen resolution: the renderer evaluates the smooth field on a coarse grid and
// only the colour map and the body mask run per pixel, so the edge is crisp and cheap.
HeatmapRequest heatmapRequest(const MapFrame& m, bool grid) {
  HeatmapRequest req;
  req.width = m.texW;
  req.height = m.texH;
  req.xmin = m.bx0, req.xmax = m.bx1, req.ymin = m.by0, req.ymax = m.by1;
  req.bodyCentreX = (m.minx + m.maxx) / 2, req.bodyCentreY = (m.miny + m.maxy) / 2;
  req.bodyHalfX = (m.maxx - m.minx) / 2 + m.margin * (grid ? 1.0f : 0.8f);
  req.bodyHalfY = (m.maxy - m.miny) / 2 + m.margin * (grid ? 1.0f : 0.8f);
  req.bodyExponent = grid ? 40.0f : 2.6f;
  req.sigma = grid ? m.spacing * 0.55f : m.spacing * 0.7f;
  return req;
}

// Body outline (the same superellipse as the shader's mask) and, for grids, the cell lines.
void drawBodyOutline(ImDrawList* dl, const MapFrame& m, const HeatmapRequest& req,
                     const SensorLayout& layout, float scale) {
  if (layout.isGrid()) {
    const float cx = m.spacing;
    for (int c = 0; c <= layout.gridCols; ++c) {
      const float x = m.minx - cx / 2 + c * cx;
      dl->AddLine(m.toScreen(x, m.by0), m.toScreen(x, m.by1), IM_COL32(120, 120, 120, 90));
    }
    for (int r = 0; r <= layout.gridRows; ++r) {
      const float y = m.miny - cx / 2 + r * cx;
      dl->AddLine(m.toScreen(m.bx0, y), m.toScreen(m.bx1, y), IM_COL32(120, 120, 120, 90));
    }
    dl->AddRect(m.toScreen(m.bx0, m.by1), m.toScreen(m.bx1, m.by0), palette::axis, 0, 0,
                1.5f * scale);
  } else {
    std::vector<ImVec2> outline;
    for (int k = 0; k < 96; ++k) {
      const double th = 2 * M_PI * k / 96;
      const double c = std::cos(th), s = std::sin(th);
      const double e = 2.0 / req.bodyExponent;
      const float x =
          req.bodyCentreX + req.bodyHalfX * float(std::copysign(std::pow(std::abs(c), e), c));
      const float y =
          req.bodyCentreY + req.bodyHalfY * float(std::copysign(std::pow(std::abs(s), e), s));
      outline.push_back(m.toScreen(x, y));
    }
    dl->AddPolyline(outline.data(), int(outline.size()), palette::axis, ImDrawFlags_Closed,
                    1.6f * scale);
  }
}

// Sensors: small dots, the top-3 ringed and numbered. Returns the sensor under the mouse, or -1.
// The heat map's colour ramp (shaders/heatmap_colour.glsl) for a reading / the bar's top.
ImU32 rampColour(float v) {
  static const float c[5][3] = {{1.000f, 0.992f, 0.902f},
                                {0.996f, 0.851f, 0.463f},
                                {0.992f, 0.553f, 0.235f},
                                {0.890f, 0.102f, 0.110f},
                                {0.502f, 0.000f, 0.149f}};
  v = std::clamp(v, 0.0f, 1.0f) * 4;
  const int i = std::min(3, int(v));
  const float f = v - float(i);
  auto ch = [&](int k) { return int(std::lround(255 * (c[i][k] + f * (c[i + 1][k] - c[i][k])))); };
  return IM_COL32(ch(0), ch(1), ch(2), 255);
}

// Each sensor's disc is filled with its own reading's colour on the bar (the smooth field
// between sensors averages neighbours, so only the disc is the sensor's exact value).
int drawSensors(ImDrawList* dl, const ViewContext& ctx, const MapFrame& m,
                const std::vector<float>& xs, const std::vector<float>& ys,
                const std::vector<int>& top3, const HeatmapRequest& req, int channels) {
  const float dot =
      std::clamp(m.spacing * m.pxPerMetre * 0.16f, 3.0f * ctx.scale, 6.0f * ctx.scale);
  int hoveredSensor = -1;
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (int i = 0; i < channels; ++i) {
    const ImVec2 p = m.toScreen(xs[i], ys[i]);
    dl->AddCircleFilled(p, dot + 1.0f * ctx.scale, IM_COL32(40, 40, 48, 220), 16);
    dl->AddCircleFilled(p, dot, rampColour(req.sensors[size_t(i)].value), 16);
    if (!ctx.screenshot && std::hypot(mouse.x - p.x, mouse.y - p.y) < std::max(dot * 2.5f, 6.0f))
      hoveredSensor = i;
  }
  for (size_t r = 0; r < top3.size(); ++r) {
    const ImVec2 p = m.toScreen(xs[top3[r]], ys[top3[r]]);
    const float ring = std::max(dot * 3.0f, 7.0f * ctx.scale);
    dl->AddCircle(p, ring, IM_COL32(20, 90, 200, 255), 24, 2.2f * ctx.scale);
    char label[24];
    std::snprintf(label, sizeof label, "%zu", r + 1);
    dl->AddText(fonts().bold, fonts().bold->FontSize, ImVec2(p.x + ring * 0.75f, p.y - ring * 1.6f),
                IM_COL32(20, 90, 200, 255), label);
  }
  return hoveredSensor;
}

// Colour bar of the readings, beside the map.
std::pair<ImVec2, ImVec2> drawReadingColourBar(ImDrawList* dl, const MapFrame& m, ImVec2 origin,
                                               float peak, float scale) {
  const ImVec2 barMin(m.imgMin.x + float(m.texW) + 14 * scale, origin.y + 10 * scale);
  const ImVec2 barMax(barMin.x + 12 * scale,
                      origin.y + std::min(float(m.texH), 200 * scale) - 4 * scale);
  char hi[16];
  std::snprintf(hi, sizeof hi, "%.0f", peak);
  ImGui::PushFont(fonts().small);
  drawColourBar(dl, barMin, barMax, rampColour, "0", hi, "reading");
  ImGui::PopFont();
  return {barMin, barMax};
}

}  // namespace

void FsrMapView::drawMap(const ViewContext& ctx, ImVec2 size) {
  const Study& study = *ctx.study;
  const int trialIndex = std::clamp(ctx.ui->playback.trial, 0, int(study.trials.size()) - 1);
  const Trial& trial = study.trials[trialIndex];
  const SensorLayout& layout = study.layout;
  const int channels = layout.channelCount();
  const int64_t samples = trial.samples();
  const double time = ctx.ui->playback.time;
  const int64_t row =
      samples > 0 ? std::clamp<int64_t>(int64_t(time * trial.sampleRate), 0, samples - 1) : 0;

  drawTrialHeader(ctx, trial, trialIndex, sampleOfTrial_);
  if (!browserInline_) drawBrowserButton(ctx);
  drawTransport(ctx, filtered_, trialIndex, time, trial.duration());

  // Map area: the heat map of the current frame.
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float mapHeight = std::max(
      60.0f, size.y - (origin.y - ImGui::GetWindowPos().y) + ImGui::GetStyle().WindowPadding.y);
  const ImVec2 area(size.x, std::max(60.0f, mapHeight));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const MapFrame m = mapFrame(layoutX_, layoutY_, layout, origin, area, ctx.scale);
  const float fullScale = layout.pressureFullScale > 0 ? layout.pressureFullScale : 1.0f;
  const float peak = std::max(trialPeak_, fullScale * 0.05f);
  HeatmapRequest req = heatmapRequest(m, layout.isGrid());
  req.sensors.resize(channels);
  for (int i = 0; i < channels; ++i) {
    const float v = samples > 0 ? trial.pressure(row, i) : 0.0f;
    req.sensors[i] = {layoutX_[i], layoutY_[i], std::clamp(v / peak, 0.0f, 1.0f)};
  }
  ImTextureID tex = ctx.heatmap ? ctx.heatmap->render(req) : nullptr;
  if (tex) {
    ImGui::SetCursorScreenPos(m.imgMin);
    ImGui::Image(tex, ImVec2(float(m.texW), float(m.texH)), ImVec2(0, 1), ImVec2(1, 0));
  } else {
    ImGui::Dummy(ImVec2(float(m.texW), float(m.texH)));
    dl->AddText(m.imgMin, palette::muted, "heat-map shader unavailable");
  }

  drawBodyOutline(dl, m, req, layout, ctx.scale);
  const int hoveredSensor = drawSensors(dl, ctx, m, layoutX_, layoutY_, top3_, req, channels);
  if (hoveredSensor >= 0 && ImGui::IsWindowHovered()) {
    const PressureChannel& ch = layout.pressure[hoveredSensor];
    ImGui::BeginTooltip();
    ImGui::Text("%s (%s)", ch.name.c_str(), ch.region.c_str());
    ImGui::Text("reading %.0f of %.0f full scale",
                samples > 0 ? trial.pressure(row, hoveredSensor) : 0.0f, fullScale);
    ImGui::TextDisabled("the colour bar runs from 0 to this trial's peak, %.0f", peak);
    ImGui::EndTooltip();
  }
  std::tie(barMin_, barMax_) = drawReadingColourBar(dl, m, origin, peak, ctx.scale);
  sensorDots_.resize(size_t(channels));
  for (int i = 0; i < channels; ++i)
    sensorDots_[size_t(i)] = {m.toScreen(layoutX_[i], layoutY_[i]), req.sensors[size_t(i)].value};
  ImGui::SetCursorScreenPos(ImVec2(origin.x, origin.y + area.y));
}

void FsrMapView::drawTraces(const ViewContext& ctx, ImVec2 size) {
  const Study& study = *ctx.study;
  const int trialIndex = std::clamp(ctx.ui->playback.trial, 0, int(study.trials.size()) - 1);
  const Trial& trial = study.trials[trialIndex];
  const int64_t n = trial.samples();
  if (n < 2 || size.y < 40) return;
  const bool accel = trial.accel.rows() == n && trial.accel.cols() == 3;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float half = accel ? size.x / 2 : size.x;
  const double duration = trial.duration();
  // Decimate to about one point per pixel so long trials stay cheap to draw.
  const int64_t stride = std::max<int64_t>(1, n / std::max(1, int(half)));
  auto series = [&](const SignalMatrix& m, int col, std::vector<double>& xs,
                    std::vector<double>& ys) {
    xs.clear(), ys.clear();
    for (int64_t r = 0; r < n; r += stride) {
      xs.push_back(double(r) / trial.sampleRate);
      ys.push_back(m(r, col));
    }
  };
  std::vector<double> xs, ys;
  // Whole-pixel widths: ImGui then draws anti-aliased lines as one textured quad a segment
  // instead of three; on llvmpipe the six traces cost ~1 ms less rasteriser CPU a frame.
  auto width = [&](float w) { return std::max(1.0f, std::round(w * ctx.scale)); };
  ImGui::PushFont(fonts().small);
  {
    double lo = 0, hi = 1;
    for (int c : top3_)
      hi = std::max(hi, double(trial.pressure.col(c).maxCoeff()));
    Axis xa{0, duration, "time (s)"};
    Axis ya{lo, hi * 1.05, "reading"};
    Chart chart(dl, origin, ImVec2(origin.x + half - 6 * ctx.scale, origin.y + size.y), xa, ya,
                ctx.scale, "Top-3 variance sensors");
    chart.drawAxes();
    std::vector<LegendItem> legend;
    static const ImU32 colours[3] = {IM_COL32(20, 90, 200, 255), IM_COL32(230, 120, 20, 255),
                                     IM_COL32(60, 160, 80, 255)};
    for (size_t r = 0; r < top3_.size(); ++r) {
      series(trial.pressure, top3_[r], xs, ys);
      chart.polyline(xs, ys, colours[r], width(1.5f), false);
      legend.push_back(
          {std::to_string(r + 1) + " " + study.layout.pressure[top3_[r]].name, colours[r], true});
    }
    const float cx = float(chart.xToScreen(ctx.ui->playback.time));
    dl->AddLine(ImVec2(cx, chart.plotMin().y), ImVec2(cx, chart.plotMax().y), palette::accent,
                1.5f * ctx.scale);
    drawLegend(dl, ImVec2(chart.plotMin().x + 6 * ctx.scale, chart.plotMin().y + 3 * ctx.scale),
               legend, ctx.scale, chart.plotMax().x - chart.plotMin().x - 12 * ctx.scale);
  }
  if (accel) {
    double lo = trial.accel.minCoeff(), hi = trial.accel.maxCoeff();
    if (hi - lo < 1e-6) lo -= 1, hi += 1;
    const double pad = 0.05 * (hi - lo);
    Axis xa{0, duration, "time (s)"};
    Axis ya{lo - pad, hi + pad, "acceleration"};
    const ImVec2 o2(origin.x + half + 6 * ctx.scale, origin.y);
    Chart chart(dl, o2, ImVec2(origin.x + size.x, origin.y + size.y), xa, ya, ctx.scale,
                "Accelerometer");
    chart.drawAxes();
    static const char* names[3] = {"x", "y", "z"};
    std::vector<LegendItem> legend;
    for (int c = 0; c < 3; ++c) {
      series(trial.accel, c, xs, ys);
      chart.polyline(xs, ys, palette::axes3[c], width(1.3f), false);
      legend.push_back({names[c], palette::axes3[c], true});
    }
    const float cx = float(chart.xToScreen(ctx.ui->playback.time));
    dl->AddLine(ImVec2(cx, chart.plotMin().y), ImVec2(cx, chart.plotMax().y), palette::accent,
                1.5f * ctx.scale);
    drawLegend(dl, ImVec2(chart.plotMin().x + 6 * ctx.scale, chart.plotMin().y + 3 * ctx.scale),
               legend, ctx.scale, chart.plotMax().x - chart.plotMin().x - 12 * ctx.scale);
  }
  ImGui::PopFont();
  ImGui::Dummy(size);
}

ImU32 readingColour(float fraction) {
  return rampColour(fraction);
}

}  // namespace ta::views
