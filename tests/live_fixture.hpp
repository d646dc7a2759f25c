#pragma once
// A small simulated study and a live model trained on it, shared by the live tests (built once
// per test program), and the first n trials as a virtual-robot playlist.
#include <memory>
#include <numeric>
#include <vector>

#include "core/live/recognizer.hpp"
#include "core/simulator/simulator.hpp"

namespace ta::testing {

struct LiveFixture {
  Study study;
  std::shared_ptr<const LiveModel> model;
  LiveFixture() {
    SimulatorOptions so;
    so.participants = 3;
    study = simulateStudy(so);
    LiveTrainOptions o;
    o.forest.trees = 40;
    model = std::make_shared<const LiveModel>(trainLiveModel(study, o));
  }
};

inline const LiveFixture& liveFixture() {
  static const LiveFixture f;
  return f;
}

inline std::vector<int> firstTrials(int n) {
  std::vector<int> t(static_cast<size_t>(n));
  std::iota(t.begin(), t.end(), 0);
  return t;
}

}  // namespace ta::testing
