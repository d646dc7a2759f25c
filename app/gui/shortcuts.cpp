#include "app/gui/shortcuts.hpp"

#include <imgui.h>

namespace ta::app {
namespace {

// The GLFW backend's key indices: letters are their upper-case ASCII codes.
constexpr int kKeyO = 'O', kKeyR = 'R', kKeyS = 'S', kKeySlash = '/';
constexpr int kKeyF1 = 290;

bool pressed(ImGuiKey key) {
  return ImGui::IsKeyPressed(ImGui::GetKeyIndex(key), false);
}

struct Shortcut {
  const char* keys;
  const char* what;
};
const Shortcut kShortcuts[] = {
    {"Space", "play or pause the trial"},
    {"Left / Right", "previous / next trial in the browser's filter"},
    {"R", "retrain with the sidebar's settings"},
    {"Esc", "cancel the running training (or close this help)"},
    {"Ctrl+O", "open a study"},
    {"Ctrl+S", "save the view under the mouse as PNG"},
    {"F1 or ?", "show or hide this help"},
};

}  // namespace

void handleShortcuts(const ShortcutActions& actions, bool& helpOpen) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto run = [](const std::function<void()>& f) {
    if (f) f();
  };
  if (ImGui::IsKeyPressed(kKeyF1, false) || (io.KeyShift && ImGui::IsKeyPressed(kKeySlash, false)))
    helpOpen = !helpOpen;
  if (pressed(ImGuiKey_Escape)) {
    if (helpOpen)
      helpOpen = false;
    else
      run(actions.cancel);
  }
  if (io.KeyCtrl) {
    if (ImGui::IsKeyPressed(kKeyO, false)) run(actions.open);
    if (ImGui::IsKeyPressed(kKeyS, false)) run(actions.saveFigure);
    return;
  }
  if (pressed(ImGuiKey_Space)) run(actions.togglePlay);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow), true)) run(actions.previous);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow), true)) run(actions.next);
  if (ImGui::IsKeyPressed(kKeyR, false)) run(actions.retrain);
}

void drawShortcutHelp(bool& open, float scale) {
  if (!open) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x / 2, display.y / 2), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(1.0f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoMove;
  if (ImGui::Begin("Keyboard shortcuts", &open, flags)) {
    if (ImGui::BeginTable("shortcuts", 2, ImGuiTableFlags_RowBg)) {
      ImGui::TableSetupColumn("keys", ImGuiTableColumnFlags_WidthFixed, 120 * scale);
      ImGui::TableSetupColumn("what");
      for (const Shortcut& s : kShortcuts) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(s.keys);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(s.what);
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

}  // namespace ta::app
