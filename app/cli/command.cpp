#include "app/cli/command.hpp"

namespace ta::app {

std::vector<CommandSpec>& commandRegistry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

std::function<int()>& defaultAction() {
  static std::function<int()> action;
  return action;
}

}  // namespace ta::app
