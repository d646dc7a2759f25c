// The everyday features of the window: keyboard shortcuts and their help, opening a study from
// inside the app (dialog with recent studies, drag-and-drop, Ctrl+O), saving the view under the
// mouse as PNG (Ctrl+S), and the settings kept between runs.
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "app/cli/study_source.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/shortcuts.hpp"
#include "io/png.hpp"
#include "views/style.hpp"

namespace ta::app {

void App::applySettings(const GuiSettings& s) {
  settings_ = s;
  ui_.alpha = s.alpha;
  ui_.options.forest.trees = s.trees;
  ui_.options.forest.mtry = s.mtry;
  ui_.options.folds = s.folds;
  ui_.options.individual = s.individual;
  ui_.lossKey = s.lossKey;
  ui_.options.decision.lossKey = s.lossKey;
  fsrMap_.setFilters({s.participantFilter, s.emotionFilter, s.gestureFilter});
  if (!s.tab.empty()) selectTab_ = s.tab;
}

GuiSettings App::collectSettings() const {
  GuiSettings s = settings_;
  s.tab = currentTab_;
  s.alpha = ui_.alpha;
  s.trees = ui_.options.forest.trees;
  s.mtry = ui_.options.forest.mtry;
  s.folds = ui_.options.folds;
  s.individual = ui_.options.individual;
  s.lossKey = ui_.lossKey;
  platform_.windowSize(s.width, s.height);
  const views::FsrMapView::Filters f = fsrMap_.filters();
  s.participantFilter = f.participant, s.emotionFilter = f.emotion, s.gestureFilter = f.gesture;
  return s;
}

void App::openStudy(const std::string& path) {
  if (loading_.valid()) {
    notice_ = "A study is still opening; try again when it is open.";
    return;
  }
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(path, ec).lexically_normal().string();
  const std::string shown = ec ? path : absolute;
  studyPath_ = shown;
  rememberStudy(settings_, shown);
  notice_.clear();
  loadStudyAsync([shown] { return openStudyOrDefault(shown); }, shown, true);
}

void App::openDroppedFiles() {
  const std::vector<std::string> dropped = platform_.takeDroppedPaths();
  if (!dropped.empty()) openStudy(dropped.front());  // one study at a time: the first
}

void App::handleKeys(const views::ViewContext& ctx) {
  if (openDialogShown_) return;  // the Open dialog has the keys (its list, Esc)
  ShortcutActions a;
  a.togglePlay = [&] { commands_.push(views::SetPlayingCommand{!ui_.playback.playing}); };
  auto step = [&](int direction) {
    const int t = fsrMap_.neighbour(ui_.playback.trial, direction);
    if (t >= 0) commands_.push(views::SelectTrialCommand{t});
  };
  a.previous = [&] { step(-1); };
  a.next = [&] { step(+1); };
  a.retrain = [&] { training_.retrain(ctx); };
  a.cancel = [&] { commands_.push(views::CancelTrainingCommand{}); };
  a.open = [&] { showOpenDialog(); };
  a.saveFigure = [&] { saveFigure_ = true; };
  handleShortcuts(a, helpOpen_);
}

void App::noteViewWindow(const char* name) {
  if (!ImGui::IsWindowHovered(ImGuiHoveredFlags_ChildWindows)) return;
  const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  hoveredView_ = {name, pos, ImVec2(pos.x + size.x, pos.y + size.y)};
}

void App::saveFigureIfRequested() {
  if (!saveFigure_) return;
  saveFigure_ = false;
  const ViewRect v = hoveredView_.name.empty()
                         ? ViewRect{"window", ImVec2(0, 0), ImGui::GetIO().DisplaySize}
                         : hoveredView_;
  try {
    io::Image frame = platform_.capture();
    const ImVec2 k = ImGui::GetIO().DisplayFramebufferScale;
    const int x0 = std::clamp(int(v.min.x * k.x), 0, frame.width);
    const int y0 = std::clamp(int(v.min.y * k.y), 0, frame.height);
    const int x1 = std::clamp(int(v.max.x * k.x), x0, frame.width);
    const int y1 = std::clamp(int(v.max.y * k.y), y0, frame.height);
    io::Image crop;
    crop.width = x1 - x0;
    crop.height = y1 - y0;
    crop.rgba.resize(size_t(crop.width) * size_t(crop.height) * 4);
    for (int y = 0; y < crop.height; ++y)
      std::copy_n(frame.rgba.begin() + (ptrdiff_t(y0 + y) * frame.width + x0) * 4, crop.width * 4,
                  crop.rgba.begin() + ptrdiff_t(y) * crop.width * 4);
    char name[96];
    std::snprintf(name, sizeof name, "touchaffect-%s-%d.png", v.name.c_str(), ++figures_);
    io::writePng(name, crop);
    notice_ = std::string("Saved ") + name + " (" + std::to_string(crop.width) + "x" +
              std::to_string(crop.height) + ")";
  } catch (const std::exception& e) {
    notice_ = std::string("Could not save the figure: ") + e.what();
  }
}

// Where the Open dialog's browser starts: the folder asked for, else the typed path's folder,
// else the study on screen's, else the working directory.
std::string App::openDialogStart() const {
  if (!openFolder_.empty()) return openFolder_;
  if (openPath_[0]) return openPath_;
  if (!studyPath_.empty()) return studyPath_;
  return ".";
}

void App::openFromDialog(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec) &&
      !std::filesystem::exists(std::filesystem::path(path) / "manifest.csv", ec)) {
    browser_.open(path);  // a plain folder: browse it
    return;
  }
  std::snprintf(openPath_, sizeof openPath_, "%s", path.c_str());
  openStudy(path);
  ImGui::CloseCurrentPopup();
}

// The path field with its Open button, then the folder's entries; a selection fills the field.
void App::drawOpenBrowser(const views::ViewContext& ctx) {
  ImGui::SetNextItemWidth(-90 * ctx.scale);
  const bool enter =
      ImGui::InputText("##path", openPath_, sizeof openPath_, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open", ImVec2(-1, 0)) || enter) && openPath_[0]) {
    openFromDialog(openPath_);
    return;
  }
  const float listHeight = std::max(120 * ctx.scale, ImGui::GetIO().DisplaySize.y * 0.4f);
  const std::optional<std::string> chosen = browser_.draw(listHeight);
  const io::StudyEntry* sel = browser_.selection();
  if (sel && sel->path != browserSynced_) {  // the browser's selection moved: show it
    browserSynced_ = sel->path;
    std::snprintf(openPath_, sizeof openPath_, "%s", sel->path.c_str());
  }
  if (chosen) openFromDialog(*chosen);
}

void App::drawOpenDialog(const views::ViewContext& ctx) {
  if (openDialog_) {
    ImGui::OpenPopup("Open a study");
    openDialog_ = false;
    browser_.open(openDialogStart());
    openFolder_.clear();
    browserSynced_.clear();
  }
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x / 2, display.y / 2), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(display.x * 0.9f, 640 * ctx.scale), 0));
  openDialogShown_ =
      ImGui::BeginPopupModal("Open a study", nullptr, ImGuiWindowFlags_NoSavedSettings);
  if (!openDialogShown_) return;
  ImGui::TextWrapped(
      "An .h5 study file, a CSV manifest, a folder with manifest.csv, or a HAART folder. "
      "Up/Down select, Enter opens, Left or Backspace goes up, Right enters a folder; files "
      "dropped onto the window open too.");
  drawOpenBrowser(ctx);
  if (!settings_.recentStudies.empty()) {
    ImGui::Separator();
    ImGui::TextUnformatted("Recent studies");
    for (const std::string& recent : settings_.recentStudies)
      if (ImGui::Selectable(recent.c_str())) {
        std::snprintf(openPath_, sizeof openPath_, "%s", recent.c_str());
        const std::string chosen = recent;  // openStudy reorders the list
        openStudy(chosen);
        ImGui::CloseCurrentPopup();
        break;
      }
  }
  ImGui::Separator();
  if (ImGui::Button("The simulated default study")) {
    ImGui::CloseCurrentPopup();
    if (!loading_.valid()) {
      studyPath_.clear();
      loadStudyAsync([] { return openStudyOrDefault(""); }, "the simulated default study", true);
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape)))
    ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

// Drawn over the interactive layout: the Open dialog and the shortcut help.
void App::drawOverlays(const views::ViewContext& ctx) {
  openDroppedFiles();
  handleKeys(ctx);
  drawOpenDialog(ctx);
  drawShortcutHelp(helpOpen_, ctx.scale);
}

}  // namespace ta::app
