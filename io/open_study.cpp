#include "io/open_study.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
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

// The recordings a manifest lists in its `file` column (relative to the manifest's folder).
void addListedFiles(const fs::path& manifest, std::vector<std::string>& files) {
  try {
    CsvReader r = CsvReader::open(manifest.string(), kMaxInputBytes, "manifest (CSV)");
    if (!r.next()) return;
    const int column = CsvHeader(r).find("file");
    if (column < 0) return;
    while (r.next())
      if (size_t(column) < r.size() && !r[size_t(column)].empty())
        files.push_back(
            (manifest.parent_path() / fs::path(std::string(r[size_t(column)]))).string());
  } catch (const std::exception&) {
    // openStudy reports what is wrong with the manifest.
  }
}

}  // namespace

std::vector<std::string> studyFiles(const std::string& path) {
  if (path.empty()) return {};
  std::error_code ec;
  const bool folder = fs::is_directory(path, ec);
  if (!folder && !hasExtension(path, {".csv"})) return {path};
  const fs::path manifest = folder ? fs::path(path) / "manifest.csv" : fs::path(path);
  const fs::path dir = manifest.parent_path();
  std::vector<std::string> files = {manifest.string(), (dir / "survey.csv").string(),
                                    (dir / "layout.csv").string()};
  addListedFiles(manifest, files);
  return files;
}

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
  requireRegularFile(path, "study (.h5 file, manifest .csv or folder)");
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
