#pragma once
// Fonts and colours shared by every view: DejaVu Sans at the UI scale, a light theme so charts
// read like figures in a paper, and one palette for the five losses / two recognisers.
#include <imgui.h>

#include <initializer_list>
#include <string>
#include <utility>

namespace ta::views {

struct Fonts {
  ImFont* regular = nullptr;
  ImFont* bold = nullptr;
  ImFont* small = nullptr;
  ImFont* title = nullptr;
  ImFont* prompt = nullptr;  // the participant's screen: 40 px * scale
};
const Fonts& fonts();

// Loads DejaVu Sans (regular, bold) from fonts-dejavu-core at 15 px * scale, falls back to
// ImGui's built-in font when the files are missing, scales the style sizes. Call once, before
// the first frame.
void applyStyle(float scale);

namespace palette {
inline constexpr ImU32 text = IM_COL32(30, 33, 38, 255);
inline constexpr ImU32 muted = IM_COL32(105, 110, 120, 255);
inline constexpr ImU32 axis = IM_COL32(70, 74, 82, 255);
inline constexpr ImU32 grid = IM_COL32(218, 221, 226, 255);
inline constexpr ImU32 panel = IM_COL32(255, 255, 255, 255);
inline constexpr ImU32 accent = IM_COL32(214, 39, 40, 255);       // highlights, current alpha
inline constexpr ImU32 recogniser = IM_COL32(31, 119, 180, 255);  // RF gestures
inline constexpr ImU32 oracle = IM_COL32(255, 127, 14, 255);      // gesture oracle
inline constexpr ImU32 direct = IM_COL32(120, 120, 120, 255);     // alpha = 1 reference
// The five near-miss losses LE, LE2, LC, LV, LA (tab10-like, colour-blind friendly order).
inline constexpr ImU32 losses[5] = {IM_COL32(31, 119, 180, 255), IM_COL32(255, 127, 14, 255),
                                    IM_COL32(44, 160, 44, 255), IM_COL32(148, 103, 189, 255),
                                    IM_COL32(140, 86, 75, 255)};
inline constexpr ImU32 axes3[3] = {IM_COL32(214, 39, 40, 255), IM_COL32(44, 160, 44, 255),
                                   IM_COL32(31, 119, 180, 255)};
}  // namespace palette

// Continues the line for an item `width` wide when it fits there (`spacing` after the last item,
// < 0: the style's), else starts a new line.
void sameLineIfFits(float width, float spacing = -1);

// Phrases left to right, `separator` between them, a line broken only between two phrases (so a
// narrow pane never splits "35.9%"); a phrase wider than the pane wraps on its own.
void textPhrases(std::initializer_list<std::string> phrases, const char* separator = ",  ");

// A bordered table with striped rows that scrolls under its frozen header row, `height` high, its
// columns (name, width weight) stretched to the width; the header row drawn. False when it is not
// visible (then no ImGui::EndTable).
bool beginStretchTable(const char* id, std::initializer_list<std::pair<const char*, float>> columns,
                       float height);

}  // namespace ta::views
