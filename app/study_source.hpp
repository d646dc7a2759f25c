#pragma once
// Where a command's study comes from: a file the user named, or the simulated default.
#include <string>

#include "core/simulator.hpp"
#include "core/study.hpp"

namespace ta::app {

// Empty path: the simulated default study (a note goes to stderr); otherwise the study file
// (any format ta::io::openStudy understands). Throws InputError for unreadable files.
ta::Study openStudyOrDefault(const std::string& pathOrEmpty,
                             const ta::SimulatorOptions& options = {});

}  // namespace ta::app
