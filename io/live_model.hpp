#pragma once
// The model bundle `touchaffect train` writes and `touchaffect live` reads: the emotion forest,
// the optional gesture forest, survey priors for fusion, the sensor layout, the class names and
// the feature options, in one file (format in docs/live.md).
#include <string>

#include "core/live/recognizer.hpp"

namespace ta::io {

std::string serializeLiveModel(const LiveModel& model);
// Throws InputError naming `source` for corrupt, truncated or foreign bytes.
LiveModel deserializeLiveModel(const std::string& bytes, const std::string& source);

void saveLiveModel(const LiveModel& model, const std::string& path);  // atomic
LiveModel loadLiveModel(const std::string& path);

}  // namespace ta::io
