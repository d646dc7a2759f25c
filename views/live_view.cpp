#include "views/live_view.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/frame_map.hpp"
#include "views/style.hpp"

namespace ta::views {

LiveSnapshot::Decision LiveSnapshot::Decision::of(const LiveEstimate& e) {
  const float p = e.emotion >= 0 ? e.fusedProbabilities[size_t(e.emotion)] : 0.0f;
  return {e.touchNumber, e.emotion, e.gesture, p, e.touchSeconds, e.truth};
}

void LiveSnapshot::addDecision(const Decision& d) {
  decisions.push_back(d);
  if (decisions.size() > kMaxDecisions)
    decisions.erase(decisions.begin(), decisions.end() - std::ptrdiff_t(kMaxDecisions));
  if (!model) return;
  score.add(emotionVerdict(*model, d.emotion, d.truth ? d.truth->emotion : -1),
            gestureVerdict(*model, d.gesture, d.truth ? d.truth->gesture : -1));
}

namespace {

// Decisions against the stream's true labels.
constexpr ImU32 kRight = IM_COL32(30, 130, 50, 255);
constexpr ImU32 kNearMiss = IM_COL32(200, 110, 0, 255);
constexpr ImU32 kWrong = IM_COL32(200, 30, 30, 255);

ImU32 verdictColour(Verdict v) {
  return v == Verdict::Right ? kRight : v == Verdict::NearMiss ? kNearMiss : kWrong;
}

// A final decision's true emotion, outlined in green on the affect grid.
void drawTrueCell(ImDrawList* dl, ImVec2 p0, float cell, const LiveSnapshot& s) {
  const LiveModel& m = *s.model;
  const LiveEstimate& e = s.estimate;
  if (!e.final || !e.truth) return;
  const int t = e.truth->emotion;
  if (t < 0 || t >= int(m.emotions.size())) return;
  const Emotion& em = m.emotions[size_t(t)];
  const int col = m.emotionsOnAffectGrid ? em.valence + 1 : t % 3;
  const int row = m.emotionsOnAffectGrid ? 1 - em.arousal : t / 3;
  const ImVec2 a(p0.x + float(col) * cell + 7, p0.y + float(row) * cell + 7);
  dl->AddRect(a, ImVec2(a.x + cell - 14, a.y + cell - 14), kRight, 0, 0, 3.0f);
  ImGui::PushFont(fonts().small);
  dl->AddText(ImVec2(a.x + 3, a.y + cell - 14 - ImGui::GetTextLineHeight() - 2), kRight, "true");
  ImGui::PopFont();
}

// "e1 distressed" as wide as `width` allows: the name cut short with a full stop, else the code
// (neighbouring cells' names never touch).
std::string cellName(const Emotion& e, float width) {
  std::string s = e.code + " " + e.name;
  if (ImGui::CalcTextSize(s.c_str()).x <= width) return s;
  for (size_t n = e.name.size(); n >= 3; --n) {
    s = e.code + " " + e.name.substr(0, n - 1) + ".";
    if (ImGui::CalcTextSize(s.c_str()).x <= width) return s;
  }
  return e.code;
}

// The affect grid: cell shading = fused probability; the decided cell outlined, its grid
// neighbours (the near misses, Chebyshev distance 1) outlined thinner.
void drawAffectGrid(ImDrawList* dl, ImVec2 p0, float size, const LiveSnapshot& s) {
  const LiveModel& m = *s.model;
  const LiveEstimate& e = s.estimate;
  const float cell = size / 3;
  for (int i = 0; i < int(m.emotions.size()); ++i) {
    const Emotion& em = m.emotions[size_t(i)];
    const int col = m.emotionsOnAffectGrid ? em.valence + 1 : i % 3;
    const int row = m.emotionsOnAffectGrid ? 1 - em.arousal : i / 3;
    const ImVec2 a(p0.x + float(col) * cell, p0.y + float(row) * cell);
    const ImVec2 b(a.x + cell, a.y + cell);
    const float p =
        e.valid && i < int(e.fusedProbabilities.size()) ? e.fusedProbabilities[size_t(i)] : 0.0f;
    dl->AddRectFilled(a, b, colourBlues(std::min(1.0f, p * 2.5f)));
    dl->AddRect(a, b, palette::grid);
    char buf[64];
    const ImU32 tc = p > 0.25f ? IM_COL32(255, 255, 255, 255) : palette::text;
    dl->AddText(ImVec2(a.x + 4, a.y + 3), tc, cellName(em, cell - 8).c_str());
    if (e.valid) {
      std::snprintf(buf, sizeof buf, "%.0f%%", 100 * p);
      drawTextCentred(dl, ImVec2((a.x + b.x) / 2, (a.y + b.y) / 2 + 6), tc, buf);
    }
  }
  if (e.valid && e.emotion >= 0 && m.emotionsOnAffectGrid) {
    const Emotion& d = m.emotions[size_t(e.emotion)];
    for (const Emotion& em : m.emotions) {
      const int dist = std::max(std::abs(em.valence - d.valence), std::abs(em.arousal - d.arousal));
      if (dist > 1) continue;
      const ImVec2 a(p0.x + float(em.valence + 1) * cell, p0.y + float(1 - em.arousal) * cell);
      dl->AddRect(ImVec2(a.x + 2, a.y + 2), ImVec2(a.x + cell - 2, a.y + cell - 2),
                  dist == 0 ? palette::accent : palette::oracle, 0, 0, dist == 0 ? 4.0f : 1.5f);
    }
  }
  drawTrueCell(dl, p0, cell, s);
  ImGui::PushFont(fonts().small);
  drawTextCentred(dl, ImVec2(p0.x + size / 2, p0.y + size + 10), palette::muted,
                  "valence: negative  ->  positive");
  drawTextVertical(dl, ImVec2(p0.x - ImGui::GetTextLineHeight() * 0.8f, p0.y + size / 2),
                   palette::muted, "arousal: low  ->  high");
  ImGui::PopFont();
}

void bars(const char* title, const std::vector<float>& p, const std::vector<std::string>& names,
          int top, ImU32 colour, float width) {
  ImGui::TextUnformatted(title);
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < idx.size(); ++i)
    idx[i] = int(i);
  if (top > 0) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](int a, int b) { return p[size_t(a)] > p[size_t(b)]; });
    idx.resize(std::min(idx.size(), size_t(top)));
  }
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float lh = ImGui::GetTextLineHeightWithSpacing();
  const float label = width * 0.38f;
  for (int i : idx) {
    const ImVec2 pos = ImGui::GetCursorScreenPos();
    dl->AddText(pos, palette::text, names[size_t(i)].c_str());
    const float v = p[size_t(i)];
    dl->AddRectFilled(ImVec2(pos.x + label, pos.y + 2),
                      ImVec2(pos.x + label + (width - label - 40) * v, pos.y + lh - 3), colour);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    dl->AddText(ImVec2(pos.x + width - 36, pos.y), palette::muted, buf);
    ImGui::Dummy(ImVec2(width, lh));
  }
}

// The running accuracy against the stream's true labels, over every touch of the stream.
void drawScore(const LiveSnapshot& s) {
  const LiveScore& sc = s.score;
  if (sc.emotionScored == 0 && sc.gestureScored == 0) {
    if (!s.decisions.empty())
      ImGui::TextColored(toVec4(palette::muted), "no true labels in this stream");
    return;
  }
  if (sc.emotionScored > 0) {
    ImGui::Text("emotion: %d of %d right (%.0f%%)", sc.emotionRight, sc.emotionScored,
                100 * sc.emotionAccuracy());
    if (s.model->emotionsOnAffectGrid) {
      ImGui::SameLine();
      ImGui::TextColored(toVec4(kNearMiss), "+%d near %s", sc.emotionNearMiss,
                         sc.emotionNearMiss == 1 ? "miss" : "misses");
    }
  }
  if (sc.gestureScored > 0)
    ImGui::Text("gesture: %d of %d right (%.0f%%)", sc.gestureRight, sc.gestureScored,
                100 * sc.gestureAccuracy());
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Every decision so far against the true labels the stream carries.");
}

// One finished touch: its decision, coloured by the verdict against the true labels (when the
// stream carries them), the true labels on hover.
void drawDecision(const LiveSnapshot& s, const LiveSnapshot::Decision& d) {
  const LiveModel& m = *s.model;
  const int te = d.truth ? d.truth->emotion : -1, tg = d.truth ? d.truth->gesture : -1;
  const Verdict ve = emotionVerdict(m, d.emotion, te), vg = gestureVerdict(m, d.gesture, tg);
  ImGui::BeginGroup();
  ImGui::Text("#%d  %.1f s ", d.touch, d.seconds);
  ImGui::SameLine(0, 0);
  const std::string emotion =
      d.emotion >= 0 ? m.emotions[size_t(d.emotion)].code + " " + m.emotions[size_t(d.emotion)].name
                     : std::string("-");
  char buf[128];
  std::snprintf(buf, sizeof buf, " %s (%.2f) ", emotion.c_str(), d.probability);
  ImGui::TextColored(toVec4(ve == Verdict::Unknown ? palette::text : verdictColour(ve)), "%s", buf);
  ImGui::SameLine(0, 0);
  const char* gesture = d.gesture >= 0 ? m.gestures[size_t(d.gesture)].c_str() : "";
  ImGui::TextColored(toVec4(vg == Verdict::Unknown ? palette::text : verdictColour(vg)), " %s",
                     gesture);
  if (ve != Verdict::Unknown && ve != Verdict::Right) {
    ImGui::SameLine();
    ImGui::TextColored(toVec4(palette::muted), "(true %s)", m.emotions[size_t(te)].code.c_str());
  }
  ImGui::EndGroup();
  if (d.truth && ImGui::IsItemHovered()) {
    std::string tip = "true labels: trial " + std::to_string(d.truth->trial);
    if (te >= 0 && te < int(m.emotions.size()))
      tip += ", " + m.emotions[size_t(te)].code + " " + m.emotions[size_t(te)].name + " (" +
             verdictName(ve) + ")";
    if (tg >= 0 && tg < int(m.gestures.size()))
      tip += ", " + m.gestures[size_t(tg)] + " (" + verdictName(vg) + ")";
    ImGui::SetTooltip("%s", tip.c_str());
  }
}

void drawRecentTouches(const LiveSnapshot& s) {
  ImGui::TextUnformatted("Recent touches");
  drawScore(s);
  for (int i = int(s.decisions.size()) - 1, k = 0; i >= 0 && k < 8; --i, ++k)
    drawDecision(s, s.decisions[size_t(i)]);
}

// Column 1: the FSR map of the incoming frame and the recent decisions.
void drawRecentColumn(const LiveSnapshot& s, const EarlyRecognitionResult* /*early*/, ImVec2 avail,
                      float colW, float scale) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  ImGui::BeginGroup();
  {
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float h = std::min(avail.y * 0.6f, colW * 0.9f);
    drawFrameMap(dl, p0, ImVec2(p0.x + colW, p0.y + h), s.model->layout, s.pressure, scale);
    ImGui::Dummy(ImVec2(colW, h));
    if (s.accel.size() == 3)
      ImGui::TextColored(toVec4(palette::muted), "accelerometer %+.2f %+.2f %+.2f g", s.accel[0],
                         s.accel[1], s.accel[2]);
    drawRecentTouches(s);
  }
  ImGui::EndGroup();
}

// Column 2: the affect grid and the probability history of the touch.
void drawTouchColumn(const LiveSnapshot& s, const EarlyRecognitionResult* /*early*/, ImVec2 avail,
                     float colW, float scale) {
  const LiveModel& m = *s.model;
  const LiveEstimate& e = s.estimate;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  ImGui::BeginGroup();
  {
    const char* state = !e.valid ? "" : (e.final || s.ended) ? "(final)" : "(updating)";
    ImGui::Text("Touch %d  %.1f s  %s", e.touchNumber, e.touchSeconds, state);
    if (*state) noteMessage(state);
    const float indent = ImGui::GetTextLineHeight() * 1.4f;  // room for the arousal label
    const ImVec2 p0(ImGui::GetCursorScreenPos().x + indent, ImGui::GetCursorScreenPos().y);
    const float size = std::min(colW - indent, avail.y * 0.5f);
    drawAffectGrid(dl, p0, size, s);
    ImGui::Dummy(ImVec2(colW, size + 22 * scale));
    const ImVec2 q0 = ImGui::GetCursorScreenPos();
    const float hh = std::max(80.0f, avail.y - (q0.y - p0.y) - 30 * scale);
    if (!s.emotionHistory.empty()) {
      Chart chart(dl, q0, ImVec2(q0.x + colW, q0.y + hh),
                  Axis(0, double(s.emotionHistory.size()), "updates"), Axis(0, 1, "P(emotion)"),
                  scale, "emotion probabilities over the stream");
      chart.drawAxes();
      const int E = int(m.emotions.size());
      for (int k = 0; k < E; ++k) {
        std::vector<double> xs, ys;
        for (size_t t = 0; t < s.emotionHistory.size(); ++t) {
          if (int(s.emotionHistory[t].size()) != E) continue;
          xs.push_back(double(t));
          ys.push_back(s.emotionHistory[t][size_t(k)]);
        }
        chart.polyline(xs, ys, colourViridis(float(k) / float(std::max(1, E - 1))),
                       k == e.emotion ? 2.5f : 1.0f, false);
      }
      if (e.valid && e.emotion >= 0) {  // name the thick line
        const std::string label = "thick: " + m.emotions[size_t(e.emotion)].code + " " +
                                  m.emotions[size_t(e.emotion)].name;
        ImGui::PushFont(fonts().small);
        dl->AddText(ImVec2(chart.plotMin().x + 6 * scale, chart.plotMin().y + 2 * scale),
                    palette::text, label.c_str());
        ImGui::PopFont();
      }
    }
    ImGui::Dummy(ImVec2(colW, hh));
  }
  ImGui::EndGroup();
}

// Column 3: the probability bars and the early-recognition chart.
void drawProbabilityColumn(const LiveSnapshot& s, const EarlyRecognitionResult* early, ImVec2 avail,
                           float colW, float scale) {
  const LiveModel& m = *s.model;
  const LiveEstimate& e = s.estimate;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  ImGui::BeginGroup();
  {
    std::vector<std::string> names;
    for (const Emotion& em : m.emotions)
      names.push_back(em.code + " " + em.name);
    if (e.valid) {
      bars("Emotion (fused)", e.fusedProbabilities, names, 0, palette::recogniser, colW);
      if (!e.gestureProbabilities.empty())
        bars("Gesture (top 5)", e.gestureProbabilities, m.gestures, 5, palette::oracle, colW);
    } else {
      ImGui::TextColored(toVec4(palette::muted), "waiting for a touch...");
    }
    if (early && !early->fractions.empty()) {
      const ImVec2 q0 = ImGui::GetCursorScreenPos();
      const float hh = std::max(120.0f, avail.y - (q0.y - ImGui::GetWindowPos().y) + 10);
      Chart chart(dl, q0, ImVec2(q0.x + colW, q0.y + std::min(hh, colW * 0.8f)),
                  Axis(0, 100, "% of gesture seen", "%"), Axis(0, 1, "accuracy"), scale,
                  "how early can it tell?");
      chart.drawAxes();
      std::vector<double> xs, ye, yg;
      for (size_t i = 0; i < early->fractions.size(); ++i)
        xs.push_back(100 * early->fractions[i]);
      ye.assign(early->emotionAccuracy.begin(), early->emotionAccuracy.end());
      chart.polyline(xs, ye, palette::recogniser, 2, true);
      if (!early->gestureAccuracy.empty()) {
        yg.assign(early->gestureAccuracy.begin(), early->gestureAccuracy.end());
        chart.polyline(xs, yg, palette::oracle, 2, true);
      }
      chart.polyline({0, 100}, {early->emotionChance, early->emotionChance}, palette::direct, 1,
                     false);
      drawLegend(dl, ImVec2(chart.plotMin().x + 6, chart.plotMin().y + 4),
                 {{"emotion", palette::recogniser, true},
                  {"gesture", palette::oracle, true},
                  {"chance", palette::direct, true}},
                 scale);
      ImGui::Dummy(ImVec2(colW, std::min(hh, colW * 0.8f)));
    }
  }
  ImGui::EndGroup();
}

}  // namespace

void LiveView::draw(const LiveSnapshot* snapshot, const EarlyRecognitionResult* early,
                    float scale) {
  if (!snapshot || !snapshot->model) {
    drawMessage("Live", "No live session. Start one with a model and a listening address.");
    return;
  }
  const LiveSnapshot& s = *snapshot;
  const LiveEstimate& e = s.estimate;
  // Frames recognised; an end-of-stream frame is counted by the stream, not recognised.
  if (s.ended)
    ImGui::Text("%s   stream ended after %llu frames (+%llu end-of-stream)", s.status.c_str(),
                static_cast<unsigned long long>(e.frames),
                static_cast<unsigned long long>(s.endOfStreamFrames));
  else
    ImGui::Text("%s   %llu frames   %s", s.status.c_str(),
                static_cast<unsigned long long>(e.frames), e.touching ? "TOUCH" : "idle");
  noteMessage(s.ended ? "stream ended" : s.status);
  ImGui::SameLine();
  ImGui::TextColored(toVec4(palette::muted),
                     "activity %.2f   problems: %llu malformed, %llu truncated, %llu late, %llu "
                     "missing   latency p50 %.2f ms p99 %.2f ms",
                     e.activity, static_cast<unsigned long long>(s.stream.malformed),
                     static_cast<unsigned long long>(s.stream.truncated),
                     static_cast<unsigned long long>(s.stream.outOfOrder),
                     static_cast<unsigned long long>(s.stream.missing), s.latencyP50 / 1000,
                     s.latencyP99 / 1000);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float colW = (avail.x - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;

  drawRecentColumn(s, early, avail, colW, scale);
  ImGui::SameLine();
  drawTouchColumn(s, early, avail, colW, scale);
  ImGui::SameLine();
  drawProbabilityColumn(s, early, avail, colW, scale);
}

}  // namespace ta::views
