#include "app/study_source.hpp"

#include <iostream>

#include "core/error.hpp"

namespace ta::app {

ta::Study openStudyOrDefault(const std::string& pathOrEmpty, const ta::SimulatorOptions& options) {
  if (pathOrEmpty.empty()) {
    std::cerr << "simulating the default study (seed " << options.seed << ")...\n";
    return ta::simulateStudy(options);
  }
  // Study files are opened through io/open_study.hpp once it lands.
  throw ta::InputError(pathOrEmpty, "opening study files is not available in this build yet");
}

}  // namespace ta::app
