#pragma once
// One entry point for "a study the user pointed at": a native .h5 file, a CSV manifest, or a
// folder holding manifest.csv. Other formats (HAART folders) add a branch in openStudy().
#include <string>

#include "core/study.hpp"

namespace ta::io {

// .h5/.hdf5 (or any file with the HDF5 signature) -> loadStudy; a .csv manifest -> importManifest
// with survey.csv and layout.csv beside it picked up when present; a directory containing
// manifest.csv -> the same. Anything else: InputError saying what was expected.
Study openStudy(const std::string& path);

}  // namespace ta::io
