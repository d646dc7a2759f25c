#pragma once
// The Open dialog's directory browser: a folder's sub-folders and study files (io/study_browse),
// up to the parent, into a folder, and a study chosen by Enter, a double click or "Open". Keyboard
// use: Up/Down (Page Up/Down, Home/End) select, Enter opens the selection (a folder holding a
// manifest.csv opens as a study, any other folder is entered), Right enters the selected folder,
// Left or Backspace goes up. The navigation is plain state (tests drive it without drawing);
// draw() adds the ImGui list and the keys.
#include <optional>
#include <string>

#include "io/study_browse.hpp"

namespace ta::app {

class StudyBrowser {
 public:
  // Lists `directory` (a file: its folder, with that file selected); the selection starts on the
  // first entry.
  void open(const std::string& directory);
  void up();  // the parent folder, with the folder we came from selected
  // Enters the selected folder (any kind); false when the selection is not a folder.
  bool enter();
  // Enter on the selection: a study file or study folder is returned (the study to open); a plain
  // folder is entered and nothing is returned.
  std::optional<std::string> activate();
  void move(int delta);  // the selection, clamped to the list
  void select(int index);

  const io::StudyListing& listing() const { return listing_; }
  const std::string& directory() const { return listing_.directory; }
  int selected() const { return selected_; }
  const io::StudyEntry* selection() const;

  // Draws the list (height in pixels) and handles its keys while no text field is being edited.
  // Returns the study chosen this frame (Enter, double click).
  std::optional<std::string> draw(float height);

 private:
  void selectName(const std::string& name);
  std::optional<std::string> handleKeys();

  io::StudyListing listing_;
  int selected_ = -1;
  bool scrollToSelection_ = false;
};

}  // namespace ta::app
