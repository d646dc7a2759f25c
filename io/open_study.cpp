#include "io/open_study.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "io/csv_import.hpp"
#include "io/csv_reader.hpp"
#include "io/haart.hpp"
#include "io/study_h5.hpp"

namespace ta::io {
namespace fs = std::filesystem;
namespace {

bool hasExtension(const fs::path& p, std::initializer_list<const char*> exts) {
  const std::string e = p.extension().string();
  for (const char* x : exts)
    if (equalsIgnoreCase(e, x)) return true;
  return false;
}

// A manifest plus the survey.csv / layout.csv found beside it.
Study importManifestFolder(const fs::path& manifest) {
  ImportOptions options;
  const fs::path dir = manifest.parent_path();
  std::error_code ec;
  if (fs::is_regular_file(dir / "survey.csv", ec))
    options.surveyPath = (dir / "survey.csv").string();
  if (fs::is_regular_file(dir / "layout.csv", ec))
    options.layoutPath = (dir / "layout.csv").string();
  return importManifest(manifest.string(), options);
}

}  // namespace

Study openStudy(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(path, "no such file or directory");
  if (fs::is_directory(p, ec)) {
    if (isHaartFolder(path)) return loadHaart(path);  // manifest.csv with HAART's columns
    if (fs::is_regular_file(p / "manifest.csv", ec))
      return importManifestFolder(p / "manifest.csv");
    throw InputError(path,
                     "directory without manifest.csv; expected a study folder with "
                     "manifest.csv (see docs/formats.md), a .csv manifest or a .h5 study file");
  }
  if (hasExtension(p, {".h5", ".hdf5", ".he5"}) || looksLikeHdf5(path)) return loadStudy(path);
  if (hasExtension(p, {".csv"})) {
    if (p.filename() == "manifest.csv" && isHaartFolder(p.parent_path().string()))
      return loadHaart(p.parent_path().string());
    return importManifestFolder(p);
  }
  throw InputError(path,
                   "unknown kind of study; expected a .h5 study file, a manifest .csv or a "
                   "folder containing manifest.csv");
}

}  // namespace ta::io
