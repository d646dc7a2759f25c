#include "views/record_view.hpp"

#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/frame_map.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

// The participant's screen: a soft background, one message at a time, nothing that flickers.
constexpr ImU32 kCalmBackground = IM_COL32(238, 241, 236, 255);
constexpr ImU32 kCalmText = IM_COL32(52, 62, 70, 255);
constexpr ImU32 kCalmMuted = IM_COL32(112, 122, 128, 255);
constexpr ImU32 kCalmAccent = IM_COL32(96, 140, 128, 255);

// Centred, wrapped text in `font` at `y`; returns the y below it.
float centredText(ImDrawList* dl, ImFont* font, float size, ImVec2 p0, float width, float y,
                  ImU32 colour, const std::string& text) {
  const float wrap = width * 0.8f;
  const ImVec2 extent = font->CalcTextSizeA(size, FLT_MAX, wrap, text.c_str());
  dl->AddText(font, size, ImVec2(p0.x + (width - extent.x) / 2, y), colour, text.c_str(), nullptr,
              wrap);
  return y + extent.y;
}

std::string lower(std::string s) {
  for (char& c : s)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The countdown: a thin bar that empties calmly.
void countdown(ImDrawList* dl, ImVec2 p0, float width, float y, float scale, double left,
               double total) {
  const float w = width * 0.5f, x = p0.x + (width - w) / 2, h = 8 * scale;
  const float f = total > 0 ? float(std::clamp(left / total, 0.0, 1.0)) : 0.f;
  dl->AddRectFilled(ImVec2(x, y), ImVec2(x + w, y + h), IM_COL32(214, 220, 214, 255), h / 2);
  dl->AddRectFilled(ImVec2(x, y), ImVec2(x + w * f, y + h), kCalmAccent, h / 2);
}

}  // namespace

RecordActions ParticipantScreen::draw(const RecordSnapshot& s, float scale) {
  RecordActions act;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + avail.x, p0.y + avail.y), kCalmBackground, 6 * scale);
  ImFont* big = fonts().prompt;
  const float bigSize = std::min(40.0f * scale, avail.y / 8);
  const float smallSize = std::max(bigSize * 0.5f, 12.0f * scale);
  float y = p0.y + avail.y * 0.28f;
  const Prompt::Kind kind = s.prompt.kind;
  if (s.paused) {
    centredText(dl, big, bigSize, p0, avail.x, y, kCalmMuted, "A short pause");
  } else if (s.done || kind == Prompt::Kind::Done) {
    y = centredText(dl, big, bigSize, p0, avail.x, y, kCalmText, "Thank you");
    centredText(dl, big, smallSize, p0, avail.x, y + 20 * scale, kCalmMuted,
                "That is all. You may let go of the robot.");
  } else if (s.resting) {
    y = centredText(dl, big, bigSize, p0, avail.x, y, kCalmText, "Rest");
    char left[64];
    std::snprintf(left, sizeof left, "%.0f s", std::ceil(s.restLeft));
    centredText(dl, big, smallSize, p0, avail.x, y + 20 * scale, kCalmMuted, left);
  } else if (kind == Prompt::Kind::Instructions) {
    y = centredText(dl, big, bigSize, p0, avail.x, p0.y + avail.y * 0.18f, kCalmText, "Welcome");
    y = centredText(dl, big, smallSize, p0, avail.x, y + 24 * scale, kCalmText, s.instructions);
    centredText(dl, big, smallSize * 0.8f, p0, avail.x, y + 30 * scale, kCalmMuted,
                "Press Space or click to begin");
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space)) ||
        ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter)))
      act.acknowledge = true;
    ImGui::InvisibleButton("##begin", avail);
    if (ImGui::IsItemClicked()) act.acknowledge = true;
    return act;
  } else if (kind == Prompt::Kind::Survey) {
    return drawSurvey(s, scale, p0, avail);
  } else if (kind == Prompt::Kind::Perform) {
    y = centredText(dl, big, smallSize, p0, avail.x, p0.y + avail.y * 0.2f, kCalmMuted,
                    "Imagine you feel");
    y = centredText(dl, big, bigSize, p0, avail.x, y + 8 * scale, kCalmText, lower(s.emotionName));
    if (!s.scenario.empty())
      y = centredText(dl, big, smallSize, p0, avail.x, y + 8 * scale, kCalmMuted, s.scenario);
    y = centredText(dl, big, smallSize, p0, avail.x, y + 36 * scale, kCalmMuted,
                    s.gestureName.empty() ? "and touch the robot as you would" : "and");
    if (!s.gestureName.empty())
      y = centredText(dl, big, bigSize, p0, avail.x, y + 8 * scale, kCalmAccent,
                      lower(s.gestureName) + " the robot");
    if (!s.gestureDescription.empty())
      y = centredText(dl, big, smallSize, p0, avail.x, y + 8 * scale, kCalmMuted,
                      s.gestureDescription);
    if (s.keyBoundaries)  // the researcher's key times the trial: no countdown
      centredText(dl, big, smallSize, p0, avail.x, y + 40 * scale,
                  s.keyTrialOpen ? kCalmAccent : kCalmMuted,
                  s.keyTrialOpen ? "recording" : "whenever you are ready");
    else
      countdown(dl, p0, avail.x, y + 40 * scale, scale, s.performSeconds - s.performElapsed,
                s.performSeconds);
  }
  ImGui::Dummy(avail);
  return act;
}

RecordActions ParticipantScreen::drawSurvey(const RecordSnapshot& s, float scale, ImVec2 p0,
                                            ImVec2 avail) {
  RecordActions act;
  if (surveyStep_ != s.prompt.step) {
    surveyStep_ = s.prompt.step;
    ratings_.clear();
  }
  ImDrawList* dl = ImGui::GetWindowDrawList();
  ImFont* big = fonts().prompt;
  const float bigSize = std::min(40.0f * scale, avail.y / 8);
  const float smallSize = std::max(bigSize * 0.5f, 12.0f * scale);
  const size_t at = std::min(ratings_.size(), s.surveyGestures.size() - 1);
  float y = centredText(dl, big, smallSize, p0, avail.x, p0.y + avail.y * 0.22f, kCalmMuted,
                        "Imagine you feel");
  y = centredText(dl, big, bigSize, p0, avail.x, y + 8 * scale, kCalmText, lower(s.emotionName));
  if (!s.scenario.empty())
    y = centredText(dl, big, smallSize, p0, avail.x, y + 8 * scale, kCalmMuted, s.scenario);
  y = centredText(dl, big, smallSize, p0, avail.x, y + 36 * scale, kCalmMuted,
                  "How likely would you be to");
  y = centredText(dl, big, bigSize, p0, avail.x, y + 8 * scale, kCalmAccent,
                  lower(s.surveyGestures.empty() ? "" : s.surveyGestures[at]) + " the robot?");
  // The scale: one big button per point, keys 1..5 too.
  const int points = s.scaleMax - s.scaleMin + 1;
  const float bw = std::min(90.0f * scale, avail.x * 0.6f / float(points)), gap = 16 * scale;
  const float total = float(points) * bw + float(points - 1) * gap;
  const float x0 = p0.x + (avail.x - total) / 2, by = y + 36 * scale;
  int chosen = -1;
  for (int k = 0; k < points; ++k) {
    const ImVec2 a(x0 + float(k) * (bw + gap), by), b(a.x + bw, by + bw * 0.75f);
    ImGui::SetCursorScreenPos(a);
    ImGui::PushID(k);
    if (ImGui::InvisibleButton("##rate", ImVec2(bw, bw * 0.75f))) chosen = s.scaleMin + k;
    const bool hovered = ImGui::IsItemHovered();
    ImGui::PopID();
    dl->AddRectFilled(a, b, hovered ? IM_COL32(214, 230, 222, 255) : IM_COL32(252, 252, 250, 255),
                      10 * scale);
    dl->AddRect(a, b, kCalmAccent, 10 * scale, 0, 1.5f * scale);
    char label[8];
    std::snprintf(label, sizeof label, "%d", s.scaleMin + k);
    const ImVec2 ext = big->CalcTextSizeA(bigSize, FLT_MAX, 0, label);
    dl->AddText(big, bigSize, ImVec2((a.x + b.x - ext.x) / 2, (a.y + b.y - ext.y) / 2), kCalmText,
                label);
  }
  // Keys 1..5: the characters typed this frame (whatever the keyboard layout).
  for (ImWchar c : ImGui::GetIO().InputQueueCharacters)
    if (c >= ImWchar('0' + s.scaleMin) && c <= ImWchar('0' + s.scaleMax)) chosen = int(c - '0');
  const float ly = by + bw * 0.75f + 10 * scale;
  dl->AddText(big, smallSize * 0.8f, ImVec2(x0, ly), kCalmMuted, s.scaleLow.c_str());
  const ImVec2 hiExt = big->CalcTextSizeA(smallSize * 0.8f, FLT_MAX, 0, s.scaleHigh.c_str());
  dl->AddText(big, smallSize * 0.8f, ImVec2(x0 + total - hiExt.x, ly), kCalmMuted,
              s.scaleHigh.c_str());
  char progress[64];
  std::snprintf(progress, sizeof progress, "%zu of %zu", at + 1, s.surveyGestures.size());
  centredText(dl, big, smallSize * 0.8f, p0, avail.x, ly + 40 * scale, kCalmMuted, progress);
  if (chosen >= 0 && ratings_.size() < s.surveyGestures.size()) {
    ratings_.push_back(chosen);
    if (ratings_.size() == s.surveyGestures.size()) act.surveyAnswer = ratings_;
  }
  ImGui::SetCursorScreenPos(ImVec2(p0.x, p0.y + avail.y));
  return act;
}

RecordActions ResearcherView::draw(const RecordSnapshot& s, float scale) {
  RecordActions act;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float mapW = std::min(avail.x * 0.5f, avail.y * 1.1f);
  ImGui::BeginChild("input", ImVec2(mapW, 0), false);
  {
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float h = std::min(avail.y * 0.6f, mapW * 0.85f);
    const int64_t preview = previewFrame_;
    previewFrame_ = -1;  // set again below while the trace is hovered or a slider dragged
    const bool previewing = preview >= 0 && s.selectedFrames && preview < s.selectedFrames->rows();
    std::vector<float> shown = s.pressure;
    if (previewing) {
      const auto row = s.selectedFrames->row(Eigen::Index(preview));
      shown.assign(row.data(), row.data() + row.size());
    }
    drawFrameMap(ImGui::GetWindowDrawList(), p0, ImVec2(p0.x + mapW, p0.y + h), s.layout, shown,
                 scale);
    ImGui::Dummy(ImVec2(mapW, h));
    if (previewing)
      ImGui::TextColored(toVec4(palette::recogniser), "%s, frame %lld of %lld (not live)",
                         s.selectedTrial.c_str(), (long long)preview,
                         (long long)s.selectedFrames->rows());
    else if (s.accel.size() == 3)
      ImGui::TextColored(toVec4(palette::muted), "accelerometer %+.2f %+.2f %+.2f g", s.accel[0],
                         s.accel[1], s.accel[2]);
    ImGui::PushStyleColor(ImGuiCol_Text, toVec4(s.inputOk ? palette::recogniser : palette::accent));
    ImGui::TextWrapped("%s: %s", s.inputOk ? "input ok" : "input problem", s.input.c_str());
    ImGui::PopStyleColor();
    ImGui::TextColored(toVec4(s.touching ? palette::accent : palette::muted), "%s",
                       s.touching ? "touch in progress" : "no touch");
    if (s.keyBoundaries)
      ImGui::TextColored(toVec4(s.keyTrialOpen ? palette::accent : palette::muted),
                         s.keyTrialOpen ? "trial open: %s ends it" : "%s starts a trial",
                         s.keyName.c_str());
    ImGui::PushFont(fonts().bold);
    ImGui::TextUnformatted("Log");
    ImGui::PopFont();
    ImGui::BeginChild("log", ImVec2(0, 0), true);
    ImGui::PushFont(fonts().small);
    for (const std::string& e : s.events)
      ImGui::TextWrapped("%s", e.c_str());
    if (!s.events.empty()) ImGui::SetScrollHereY(1.0f);  // the newest in view
    ImGui::PopFont();
    ImGui::EndChild();
  }
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("trials", ImVec2(0, 0), false);
  ImGui::PushFont(fonts().title);
  ImGui::Text("%s", s.done ? "protocol done" : s.promptText.c_str());
  ImGui::PopFont();
  ImGui::TextColored(toVec4(palette::muted), "emotion %d of %d  -  %zu trials recorded",
                     s.emotionOrdinal, s.emotions, s.trials.size());
  if (ImGui::Button(s.paused ? "Resume" : "Pause")) act.pause = !s.paused;
  ImGui::SameLine();
  if (ImGui::Button("Redo last")) act.redoLast = true;
  ImGui::SameLine();
  const bool haveSelection = selected_ >= 0 && selected_ < int(s.trials.size());
  if (!haveSelection) ImGui::BeginDisabled();
  if (ImGui::Button("Discard") && haveSelection) act.discard = s.trials[size_t(selected_)].id;
  if (!haveSelection) ImGui::EndDisabled();
  const float editorHeight = haveSelection ? 190 * scale : 0;
  const float tableHeight = std::max(60 * scale, ImGui::GetContentRegionAvail().y - editorHeight);
  if (beginStretchTable("trials",
                        {{"trial", 1.8f}, {"emotion", 1.2f}, {"gesture", 1.1f}, {"length", 1.1f}},
                        tableHeight)) {
    for (int i = 0; i < int(s.trials.size()); ++i) {
      const auto& t = s.trials[size_t(i)];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (ImGui::Selectable(t.id.c_str(), selected_ == i, ImGuiSelectableFlags_SpanAllColumns)) {
        selected_ = i;
        act.select = t.id;
      }
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.emotion.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.gesture.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.1f s%s%s", s.sampleRate > 0 ? double(t.frames) / s.sampleRate : 0.0,
                  t.frames < t.recordedFrames ? " trimmed" : "", t.note.empty() ? "" : " *");
    }
    ImGui::EndTable();
  }
  if (haveSelection) drawTrialEditor(s, scale, act);
  ImGui::EndChild();
  return act;
}

// The selected trial's trace (summed pressure per recorded frame) with the kept range, the range's
// first and last frame, and the note.
void ResearcherView::drawTrialEditor(const RecordSnapshot& s, float scale, RecordActions& act) {
  const auto& t = s.trials[size_t(selected_)];
  if (editing_ != t.id) {
    editing_ = t.id;
    first_ = t.first;
    last_ = t.first + t.frames - 1;
    std::snprintf(note_, sizeof note_, "%s", t.note.c_str());
  }
  const int64_t lastFrame = std::max<int64_t>(t.recordedFrames - 1, 1);
  if (s.selectedTrial == t.id && !s.selectedTrace.empty()) {
    const ImVec2 size(ImGui::GetContentRegionAvail().x, 70 * scale);
    ImGui::PlotLines("##trace", s.selectedTrace.data(), int(s.selectedTrace.size()), 0, nullptr,
                     0.0f, FLT_MAX, size);
    // The kept range, shaded over the trace; the frame under the mouse previewed in the map.
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    const float n = float(std::max<size_t>(s.selectedTrace.size() - 1, 1));
    if (ImGui::IsItemHovered() && b.x > a.x)
      previewFrame_ =
          std::clamp(int64_t(std::lround((ImGui::GetIO().MousePos.x - a.x) / (b.x - a.x) * n)),
                     int64_t(0), int64_t(n));
    const float x0 = a.x + (b.x - a.x) * float(first_) / n;
    const float x1 = a.x + (b.x - a.x) * float(last_) / n;
    ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(x0, a.y), ImVec2(x1, b.y),
                                              IM_COL32(31, 119, 180, 50));
  }
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.35f);
  const int64_t zero = 0;
  ImGui::SliderScalar("first", ImGuiDataType_S64, &first_, &zero, &lastFrame);
  if (ImGui::IsItemActive()) previewFrame_ = first_;
  ImGui::SameLine();
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.5f);
  ImGui::SliderScalar("last", ImGuiDataType_S64, &last_, &zero, &lastFrame);
  if (ImGui::IsItemActive()) previewFrame_ = last_;
  last_ = std::max(last_, first_ + 1);
  if (ImGui::Button("Trim")) {
    TrialEditAction e;
    e.trial = t.id;
    e.edit.trim = true;
    e.edit.first = first_;
    e.edit.end = last_ + 1;
    act.edit = e;
  }
  ImGui::SameLine();
  if (ImGui::Button("Whole trial")) {
    TrialEditAction e;
    e.trial = t.id;
    e.edit.untrim = true;
    act.edit = e;
    first_ = 0;
    last_ = lastFrame;
  }
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.7f);
  ImGui::InputText("##note", note_, sizeof note_);
  ImGui::SameLine();
  if (ImGui::Button("Save note")) {
    TrialEditAction e;
    e.trial = t.id;
    e.edit.setNote = true;
    e.edit.note = note_;
    act.edit = e;
  }
}

}  // namespace ta::views
