#include "views/style.hpp"

#include <filesystem>

namespace ta::views {
namespace {
Fonts gFonts;

ImFont* loadFont(const char* file, float size) {
  static const char* dirs[] = {"/usr/share/fonts/truetype/dejavu/", "/usr/share/fonts/dejavu/",
                               "/usr/local/share/fonts/"};
  for (const char* dir : dirs) {
    const std::string path = std::string(dir) + file;
    if (std::filesystem::exists(path)) {
      ImFontConfig config;
      config.OversampleH = 2;
      config.OversampleV = 1;
      config.PixelSnapH = true;
      static const ImWchar ranges[] = {0x0020, 0x00FF, 0x0370, 0x03FF,  // Latin-1, Greek (alpha)
                                       0x2010, 0x2027, 0x2190, 0x2193,  // dashes, arrows
                                       0x2212, 0x2212, 0x2264, 0x2265, 0x25B6, 0x25B6, 0};
      return ImGui::GetIO().Fonts->AddFontFromFileTTF(path.c_str(), size, &config, ranges);
    }
  }
  return nullptr;
}
}  // namespace

const Fonts& fonts() {
  return gFonts;
}

void applyStyle(float scale) {
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  gFonts.regular = loadFont("DejaVuSans.ttf", 15.0f * scale);
  if (!gFonts.regular) {
    ImFontConfig config;
    config.SizePixels = 13.0f * scale;
    gFonts.regular = io.Fonts->AddFontDefault(&config);
  }
  gFonts.bold = loadFont("DejaVuSans-Bold.ttf", 15.0f * scale);
  gFonts.small = loadFont("DejaVuSans.ttf", 12.5f * scale);
  gFonts.title = loadFont("DejaVuSans-Bold.ttf", 17.0f * scale);
  if (!gFonts.bold) gFonts.bold = gFonts.regular;
  if (!gFonts.small) gFonts.small = gFonts.regular;
  if (!gFonts.title) gFonts.title = gFonts.bold;
  gFonts.prompt = loadFont("DejaVuSans.ttf", 40.0f * scale);
  if (!gFonts.prompt) gFonts.prompt = gFonts.title;
  io.FontDefault = gFonts.regular;

  ImGuiStyle style;
  ImGui::StyleColorsLight(&style);
  style.WindowRounding = 4;
  style.ChildRounding = 3;
  style.FrameRounding = 3;
  style.GrabRounding = 3;
  style.PopupRounding = 3;
  style.TabRounding = 3;
  style.ScrollbarRounding = 6;
  style.WindowBorderSize = 1;
  style.FrameBorderSize = 1;
  style.WindowPadding = ImVec2(10, 8);
  style.FramePadding = ImVec2(7, 4);
  style.ItemSpacing = ImVec2(8, 6);
  style.WindowTitleAlign = ImVec2(0.0f, 0.5f);
  ImVec4* c = style.Colors;
  c[ImGuiCol_Text] = ImVec4(0.12f, 0.13f, 0.15f, 1);
  c[ImGuiCol_TextDisabled] = ImVec4(0.45f, 0.47f, 0.50f, 1);
  c[ImGuiCol_WindowBg] = ImVec4(0.985f, 0.985f, 0.99f, 1);
  // Children are transparent: an opaque child background is one more full-size blended layer per
  // panel, and on llvmpipe overdraw is most of a frame's cost (bench/bench_frame).
  c[ImGuiCol_ChildBg] = ImVec4(0, 0, 0, 0);
  c[ImGuiCol_PopupBg] = ImVec4(1, 1, 1, 0.98f);
  c[ImGuiCol_Border] = ImVec4(0.80f, 0.82f, 0.85f, 1);
  c[ImGuiCol_FrameBg] = ImVec4(0.95f, 0.96f, 0.97f, 1);
  c[ImGuiCol_FrameBgHovered] = ImVec4(0.88f, 0.92f, 0.97f, 1);
  c[ImGuiCol_FrameBgActive] = ImVec4(0.82f, 0.88f, 0.96f, 1);
  c[ImGuiCol_TitleBg] = ImVec4(0.86f, 0.89f, 0.93f, 1);
  c[ImGuiCol_TitleBgActive] = ImVec4(0.86f, 0.89f, 0.93f, 1);
  c[ImGuiCol_TitleBgCollapsed] = ImVec4(0.86f, 0.89f, 0.93f, 1);
  c[ImGuiCol_MenuBarBg] = ImVec4(0.93f, 0.94f, 0.95f, 1);
  c[ImGuiCol_Button] = ImVec4(0.90f, 0.92f, 0.95f, 1);
  c[ImGuiCol_ButtonHovered] = ImVec4(0.78f, 0.86f, 0.95f, 1);
  c[ImGuiCol_ButtonActive] = ImVec4(0.66f, 0.78f, 0.93f, 1);
  c[ImGuiCol_Header] = ImVec4(0.84f, 0.89f, 0.96f, 1);
  c[ImGuiCol_HeaderHovered] = ImVec4(0.76f, 0.85f, 0.96f, 1);
  c[ImGuiCol_HeaderActive] = ImVec4(0.68f, 0.80f, 0.95f, 1);
  c[ImGuiCol_Tab] = ImVec4(0.88f, 0.90f, 0.93f, 1);
  c[ImGuiCol_TabHovered] = ImVec4(0.76f, 0.85f, 0.96f, 1);
  c[ImGuiCol_TabActive] = ImVec4(1, 1, 1, 1);
  c[ImGuiCol_PlotHistogram] = ImVec4(0.12f, 0.47f, 0.71f, 1);
  c[ImGuiCol_CheckMark] = ImVec4(0.12f, 0.47f, 0.71f, 1);
  c[ImGuiCol_SliderGrab] = ImVec4(0.12f, 0.47f, 0.71f, 1);
  c[ImGuiCol_SliderGrabActive] = ImVec4(0.08f, 0.36f, 0.60f, 1);
  c[ImGuiCol_TableHeaderBg] = ImVec4(0.91f, 0.93f, 0.95f, 1);
  c[ImGuiCol_TableRowBgAlt] = ImVec4(0.96f, 0.97f, 0.98f, 1);
  style.ScaleAllSizes(scale);
  ImGui::GetStyle() = style;
}

void sameLineIfFits(float width, float spacing) {
  ImGui::SameLine(0, spacing);
  if (ImGui::GetContentRegionAvail().x < width) ImGui::NewLine();
}

void textPhrases(std::initializer_list<std::string> phrases, const char* separator) {
  size_t i = 0;
  for (const std::string& phrase : phrases) {
    const std::string text = ++i < phrases.size() ? phrase + separator : phrase;
    const float width = ImGui::CalcTextSize(text.c_str()).x;
    if (i > 1) sameLineIfFits(width, 0);
    if (width > ImGui::GetContentRegionAvail().x)
      ImGui::TextWrapped("%s", text.c_str());
    else
      ImGui::TextUnformatted(text.c_str());
  }
}

bool beginStretchTable(const char* id, std::initializer_list<std::pair<const char*, float>> columns,
                       float height) {
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp;
  if (!ImGui::BeginTable(id, int(columns.size()), flags, ImVec2(0, height))) return false;
  ImGui::TableSetupScrollFreeze(0, 1);
  for (const auto& [name, weight] : columns)
    ImGui::TableSetupColumn(name, ImGuiTableColumnFlags_WidthStretch, weight);
  ImGui::TableHeadersRow();
  return true;
}

}  // namespace ta::views
