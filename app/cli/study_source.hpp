#pragma once
// Where a command's study comes from: a file the user named, or the simulated default.
#include <CLI/CLI.hpp>
#include <string>

#include "core/simulator/simulator.hpp"
#include "core/study.hpp"

namespace ta::app {

// Empty path: the simulated default study (a note goes to stderr); otherwise the study file
// (any format ta::io::openStudy understands). Throws InputError for unreadable files.
ta::Study openStudyOrDefault(const std::string& pathOrEmpty,
                             const ta::SimulatorOptions& options = {});

// Adds the simulator's options (--seed, --participants, --scale, the knobs) to a command, bound
// to `options`, in the option group `group`. `touchaffect simulate` uses it; any command that
// simulates its study when given no file may too.
void addSimulatorOptions(CLI::App& sub, ta::SimulatorOptions& options,
                         const std::string& group = "Simulator");

}  // namespace ta::app
