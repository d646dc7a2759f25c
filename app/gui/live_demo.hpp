#pragma once
// A live session without a network, for the headless export and tests: the virtual robot plays
// trials straight into a LiveRecognizer on the calling thread, and the state a LiveSession would
// have published at a chosen moment becomes the Live view's snapshot. The model is trained on
// every other participant, so the replayed touches are ones the forests never saw.
#include <memory>
#include <string>
#include <vector>

#include "core/live/recognizer.hpp"
#include "core/study.hpp"
#include "views/live_view.hpp"

namespace ta::app {

struct LiveReplayOptions {
  std::vector<int> trials;    // played in order (trial indices); the last one is cut short
  double stopFraction = 0.6;  // the snapshot is taken this far into the last trial
  double restSeconds = 3.0;   // between trials (the virtual robot's default; > 1.5 s offset)
  LiveOptions live;
  bool measureLatency = true;  // false: latency figures stay NaN (deterministic pictures)
  std::string status;          // the snapshot's status line
};

// Replays `options.trials` of `study` through `model` and returns the snapshot at the stop point
// (emotion history and finished touches as a LiveSession keeps them). Throws InputError when a
// trial index is out of range or the study does not match the model's channels.
std::shared_ptr<const views::LiveSnapshot> replayLive(const Study& study,
                                                      std::shared_ptr<const LiveModel> model,
                                                      const LiveReplayOptions& options);

// What the export shows: a live model trained on all participants but one (`trees` per forest),
// and up to `touches` trials of the held-out participant, ending on `lastTrial` when it belongs
// to them. Null (and `why` set) when the study cannot have a live model (no emotions, one
// participant, no trials). The features of the whole trials are extracted once and shared by the
// live model and the early-recognition CV; the CV runs on a thread of its own while the model
// trains and the (single-threaded) replay plays.
struct LiveDemo {
  std::shared_ptr<const LiveModel> model;
  std::shared_ptr<const views::LiveSnapshot> snapshot;
  std::shared_ptr<const EarlyRecognitionResult> early;  // null unless requested
  std::string why;
};
struct LiveDemoOptions {
  int trees = 100;
  int touches = 4;
  int lastTrial = -1;    // preferred final trial (-1: any trial of the held-out participant)
  int earlyFolds = 0;    // > 0: also measure early recognition (k-fold, `trees` trees)
  int earlyTrees = 100;  // forests of the early-recognition CV
  uint64_t seed = 1;
  // Features of every trial of the study with the default FeatureOptions, when the caller has
  // them already (one row per trial); null: extracted here, once, for the live model and the CV.
  std::shared_ptr<const FeatureMatrix> features = nullptr;
};
LiveDemo makeLiveDemo(const Study& study, const LiveDemoOptions& options);

}  // namespace ta::app
