#pragma once
// One entry point for "a study the user pointed at": a native .h5 file, a CSV manifest, or a
// folder holding manifest.csv. Other formats (HAART folders) add a branch in openStudy().
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta::io {

// .h5/.hdf5 (or any file with the HDF5 signature) -> loadStudy; a .csv manifest -> importManifest
// with survey.csv and layout.csv beside it picked up when present; a directory containing
// manifest.csv -> the same. Anything else: InputError saying what was expected.
Study openStudy(const std::string& path);

// The files openStudy(path) reads: the path itself, and for a manifest or a folder, its
// manifest.csv, the survey.csv and layout.csv beside it and the recordings it lists (so a command
// can refuse to write over one of them). A manifest that cannot be read lists no recordings.
std::vector<std::string> studyFiles(const std::string& path);

}  // namespace ta::io
