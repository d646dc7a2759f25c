#include "app/gui/study_browser.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::app {
namespace fs = std::filesystem;

void StudyBrowser::open(const std::string& directory) {
  std::error_code ec;
  fs::path dir(directory.empty() ? "." : directory);
  std::string file;
  if (!fs::is_directory(dir, ec)) {  // a file (or a path that is gone): its folder
    file = dir.filename().string();
    dir = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) dir = ".";
  }
  listing_ = io::listStudyDirectory(dir.string());
  selected_ = listing_.entries.empty() ? -1 : 0;
  if (!file.empty()) selectName(file);
  scrollToSelection_ = true;
}

void StudyBrowser::up() {
  const fs::path dir(listing_.directory);
  if (!dir.has_parent_path() || dir.parent_path() == dir) return;  // the root
  const std::string from = dir.filename().string();
  listing_ = io::listStudyDirectory(dir.parent_path().string());
  selected_ = listing_.entries.empty() ? -1 : 0;
  selectName(from);
  scrollToSelection_ = true;
}

bool StudyBrowser::enter() {
  const io::StudyEntry* s = selection();
  if (!s || s->kind == io::StudyEntry::Kind::StudyFile) return false;
  open(s->path);
  return true;
}

std::optional<std::string> StudyBrowser::activate() {
  const io::StudyEntry* s = selection();
  if (!s) return std::nullopt;
  if (s->kind == io::StudyEntry::Kind::Folder) {
    enter();
    return std::nullopt;
  }
  return s->path;
}

void StudyBrowser::move(int delta) {
  if (listing_.entries.empty()) return;
  select(std::clamp(selected_ + delta, 0, int(listing_.entries.size()) - 1));
}

void StudyBrowser::select(int index) {
  if (index < 0 || index >= int(listing_.entries.size())) return;
  selected_ = index;
  scrollToSelection_ = true;
}

const io::StudyEntry* StudyBrowser::selection() const {
  if (selected_ < 0 || selected_ >= int(listing_.entries.size())) return nullptr;
  return &listing_.entries[size_t(selected_)];
}

void StudyBrowser::selectName(const std::string& name) {
  for (size_t i = 0; i < listing_.entries.size(); ++i)
    if (listing_.entries[i].name == name) selected_ = int(i);
}

std::optional<std::string> StudyBrowser::handleKeys() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || io.KeyCtrl) return std::nullopt;  // the path field has the keys
  const auto pressed = [](ImGuiKey k) { return ImGui::IsKeyPressed(ImGui::GetKeyIndex(k), true); };
  const int page = 10;
  if (pressed(ImGuiKey_DownArrow)) move(+1);
  if (pressed(ImGuiKey_UpArrow)) move(-1);
  if (pressed(ImGuiKey_PageDown)) move(+page);
  if (pressed(ImGuiKey_PageUp)) move(-page);
  if (pressed(ImGuiKey_Home)) select(0);
  if (pressed(ImGuiKey_End)) select(int(listing_.entries.size()) - 1);
  if (pressed(ImGuiKey_RightArrow)) enter();
  if (pressed(ImGuiKey_LeftArrow) || pressed(ImGuiKey_Backspace)) up();
  if (pressed(ImGuiKey_Enter) || pressed(ImGuiKey_KeyPadEnter)) return activate();
  return std::nullopt;
}

namespace {

std::string entryLabel(const io::StudyEntry& e) {
  char size[32] = "";
  if (e.kind == io::StudyEntry::Kind::StudyFile) {
    const double b = double(e.bytes);
    if (b >= 1e9)
      std::snprintf(size, sizeof size, "%.1f GB", b / 1e9);
    else if (b >= 1e6)
      std::snprintf(size, sizeof size, "%.1f MB", b / 1e6);
    else if (b >= 1e3)
      std::snprintf(size, sizeof size, "%.0f kB", b / 1e3);
    else
      std::snprintf(size, sizeof size, "%.0f B", b);
  }
  std::string label = e.name;
  if (e.kind != io::StudyEntry::Kind::StudyFile) label += '/';
  if (e.kind == io::StudyEntry::Kind::StudyFolder) label.append("   (study folder)");
  if (e.kind == io::StudyEntry::Kind::StudyFile) label.append("   ").append(size);
  return label;
}

}  // namespace

std::optional<std::string> StudyBrowser::draw(float height) {
  std::optional<std::string> chosen = handleKeys();
  if (ImGui::Button("Up")) up();
  ImGui::SameLine();
  ImGui::TextUnformatted(listing_.directory.c_str());
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", listing_.directory.c_str());
  if (!ImGui::BeginChild("##entries", ImVec2(0, height), true)) {
    ImGui::EndChild();
    return chosen;
  }
  if (!listing_.error.empty())
    ImGui::TextColored(views::toVec4(views::palette::accent), "cannot read this folder: %s",
                       listing_.error.c_str());
  else if (listing_.entries.empty())
    ImGui::TextColored(views::toVec4(views::palette::muted), "no folders or study files here");
  const std::string shown = listing_.directory;
  for (size_t i = 0; i < listing_.entries.size(); ++i) {
    const io::StudyEntry& e = listing_.entries[i];
    const bool sel = int(i) == selected_;
    ImGui::PushID(int(i));
    const bool folder = e.kind == io::StudyEntry::Kind::Folder;
    if (!folder) ImGui::PushStyleColor(ImGuiCol_Text, views::toVec4(views::palette::recogniser));
    if (ImGui::Selectable(entryLabel(e).c_str(), sel, ImGuiSelectableFlags_AllowDoubleClick)) {
      selected_ = int(i);
      if (ImGui::IsMouseDoubleClicked(0)) chosen = activate();
    }
    if (!folder) ImGui::PopStyleColor();
    if (sel && scrollToSelection_) ImGui::SetScrollHereY(0.5f);
    ImGui::PopID();
    if (chosen || listing_.directory != shown) break;  // chosen, or a folder entered
  }
  if (listing_.truncated)
    ImGui::TextColored(views::toVec4(views::palette::muted), "(only the first %zu entries)",
                       listing_.entries.size());
  scrollToSelection_ = false;
  ImGui::EndChild();
  return chosen;
}

}  // namespace ta::app
