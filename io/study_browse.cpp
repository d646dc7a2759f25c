#include "io/study_browse.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "io/csv_reader.hpp"

namespace ta::io {
namespace fs = std::filesystem;

bool isStudyFileName(const std::string& name) {
  const std::string e = fs::path(name).extension().string();
  for (const char* x : {".h5", ".hdf5", ".he5", ".csv"})
    if (equalsIgnoreCase(e, x)) return true;
  return false;
}

namespace {

// One directory entry as the Open dialog shows it; false when it is not shown.
bool classify(const fs::directory_entry& d, StudyEntry& out) {
  std::error_code ec;
  out.name = d.path().filename().string();
  out.path = d.path().string();
  if (out.name.empty() || out.name[0] == '.') return false;
  if (d.is_directory(ec)) {
    out.kind = fs::is_regular_file(d.path() / "manifest.csv", ec) ? StudyEntry::Kind::StudyFolder
                                                                  : StudyEntry::Kind::Folder;
    return true;
  }
  if (!d.is_regular_file(ec) || !isStudyFileName(out.name)) return false;
  out.kind = StudyEntry::Kind::StudyFile;
  out.bytes = d.file_size(ec);
  if (ec) out.bytes = 0;
  return true;
}

}  // namespace

StudyListing listStudyDirectory(const std::string& directory) {
  StudyListing l;
  std::error_code ec;
  fs::path dir = fs::absolute(directory.empty() ? fs::path(".") : fs::path(directory), ec);
  l.directory = (ec ? fs::path(directory) : dir.lexically_normal()).string();
  if (l.directory.size() > 1 && l.directory.back() == '/') l.directory.pop_back();
  fs::directory_iterator it(l.directory, fs::directory_options::skip_permission_denied, ec);
  if (ec) {
    l.error = ec.message();
    return l;
  }
  for (const fs::directory_iterator end; it != end; it.increment(ec)) {
    if (ec) {
      l.error = ec.message();
      break;
    }
    if (l.entries.size() >= StudyListing::kMaxEntries) {
      l.truncated = true;
      break;
    }
    StudyEntry e;
    if (classify(*it, e))
      l.entries.push_back(std::move(e));
    else
      ++l.skipped;
  }
  std::sort(l.entries.begin(), l.entries.end(), [](const StudyEntry& a, const StudyEntry& b) {
    const bool fa = a.kind != StudyEntry::Kind::StudyFile,
               fb = b.kind != StudyEntry::Kind::StudyFile;
    if (fa != fb) return fa;
    const auto lower = [](unsigned char c) { return char(std::tolower(c)); };
    std::string x(a.name.size(), ' '), y(b.name.size(), ' ');
    std::transform(a.name.begin(), a.name.end(), x.begin(), lower);
    std::transform(b.name.begin(), b.name.end(), y.begin(), lower);
    return x != y ? x < y : a.name < b.name;
  });
  return l;
}

}  // namespace ta::io
