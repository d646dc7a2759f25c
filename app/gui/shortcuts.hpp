#pragma once
// The app's keyboard shortcuts and the help overlay that lists them (F1 or ?).
#include <functional>

namespace ta::app {

struct ShortcutActions {
  std::function<void()> togglePlay;  // Space
  std::function<void()> previous;    // Left: the previous trial in the browser's filter
  std::function<void()> next;        // Right
  std::function<void()> retrain;     // R: with the sidebar's settings
  std::function<void()> cancel;      // Esc: the running training
  std::function<void()> open;        // Ctrl+O: open a study
  std::function<void()> saveFigure;  // Ctrl+S: the view under the mouse as PNG
};

// Runs the actions of the keys pressed this frame; none while a text field has the keyboard.
// F1 or ? toggles `helpOpen`; Esc closes the help first.
void handleShortcuts(const ShortcutActions& actions, bool& helpOpen);
// The overlay listing the shortcuts, centred, while `open`.
void drawShortcutHelp(bool& open, float scale);

}  // namespace ta::app
