#include "app/cli/stop_signals.hpp"

namespace ta::app {
namespace {
std::atomic<std::atomic<bool>*> gFlag{nullptr};
extern "C" void onStopSignal(int) {
  if (std::atomic<bool>* f = gFlag.load()) f->store(true);
}
}  // namespace

StopOnSignals::StopOnSignals(std::atomic<bool>& flag) {
  flag.store(false);
  gFlag.store(&flag);
  oldInt_ = std::signal(SIGINT, onStopSignal);
  oldTerm_ = std::signal(SIGTERM, onStopSignal);
}

StopOnSignals::~StopOnSignals() {
  std::signal(SIGINT, oldInt_);
  std::signal(SIGTERM, oldTerm_);
  gFlag.store(nullptr);
}

}  // namespace ta::app
