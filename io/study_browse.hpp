#pragma once
// What the GUI's Open dialog lists in a folder: its sub-folders (those holding a manifest.csv are
// studies themselves) and the files openStudy reads (.h5/.hdf5/.he5 study files, .csv manifests),
// sorted folders first, by name (ignoring case). Hidden entries (a leading dot) are left out.
#include <cstdint>
#include <string>
#include <vector>

namespace ta::io {

struct StudyEntry {
  enum class Kind { Folder, StudyFolder, StudyFile };
  std::string name;  // the entry's file name, without its folder
  std::string path;  // folder / name
  Kind kind = Kind::Folder;
  uintmax_t bytes = 0;  // a file's size; 0 for folders
};

struct StudyListing {
  std::string directory;  // absolute, normalised
  std::vector<StudyEntry> entries;
  size_t skipped = 0;      // entries that are neither folders nor study files
  std::string error;       // why the folder could not be read (empty when it could)
  bool truncated = false;  // more than kMaxEntries entries: the rest are not listed
  static constexpr size_t kMaxEntries = 10000;
};

// Lists `directory` (never throws: an unreadable folder comes back with `error` set and no
// entries).
StudyListing listStudyDirectory(const std::string& directory);

// True for a file name openStudy reads as a study: .h5, .hdf5, .he5 or .csv (any case).
bool isStudyFileName(const std::string& name);

}  // namespace ta::io
