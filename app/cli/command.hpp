#pragma once
// Subcommands register themselves: each app/commands/*.cpp defines one static CommandRegistration,
// so adding a command never touches main.cpp.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ta::app {

struct CommandSpec {
  std::string name;
  std::string summary;
  // Adds options to `sub` and sets sub->callback(...). The callback returns normally on success
  // and throws ta::InputError / std::runtime_error on failure (exit code 1).
  std::function<void(CLI::App& sub)> configure;
  int order = 100;  // position in --help
};

std::vector<CommandSpec>& commandRegistry();

struct CommandRegistration {
  explicit CommandRegistration(CommandSpec spec) { commandRegistry().push_back(std::move(spec)); }
};

// Run when `touchaffect` is given no command (the GUI when a display exists). Set by the GUI code.
std::function<int()>& defaultAction();

}  // namespace ta::app
