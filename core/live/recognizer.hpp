#pragma once
// Live recognition (docs/live.md): frames arrive one at a time; a Segmenter finds the touch; while
// it lasts, the paper's features are computed over the touch so far (or its last window seconds)
// and the trained forests give emotion and gesture probabilities, updated as frames arrive.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/learners/trained_model.hpp"
#include "core/live/segmenter.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/study.hpp"

namespace ta {

// Everything recognition needs, as trained by `touchaffect train` (saved by io/live_model.hpp).
struct LiveModel {
  SensorLayout layout;            // channel count, accelerometer, positions for the FSR map
  std::vector<Emotion> emotions;  // class order of `emotion`
  bool emotionsOnAffectGrid = false;
  std::vector<std::string> gestures;  // class order of `gesture` (empty without a gesture model)
  double sampleRate = 50;             // Hz, the training study's rate (feature 8 depends on it)
  FeatureOptions features;
  TrainedModel emotion;                 // the forest or another learner (LiveTrainOptions::learner)
  std::optional<TrainedModel> gesture;  // the same kind of learner as `emotion`
  // P(e | g): gestures x emotions, from the survey (core/evaluation/fusion.hpp); empty = no fusion.
  Eigen::MatrixXd emotionGivenGesture;
  std::string description;  // provenance: study, learner (or trees), seed

  bool hasGesture() const { return gesture.has_value(); }
  bool canFuse() const {
    return hasGesture() && emotionGivenGesture.rows() == int(gestures.size()) &&
           emotionGivenGesture.cols() == int(emotions.size());
  }
};

// Trains both forests on every trial of `study` (the model a live session uses). Throws
// InputError if the study has no emotion labels.
struct LiveTrainOptions {
  LearnerChoice learner;  // the forest (default) or another learner, tuned inside the study
  ForestOptions forest;   // the forest's options; its seed and threads serve every learner
  FeatureOptions features;
  bool gesture = true;  // also train the gesture recogniser (and keep the survey priors)
};
LiveModel trainLiveModel(const Study& study, const LiveTrainOptions& options,
                         Progress* progress = nullptr);
// The same on features computed beforehand (shared with other work): `features` has one row per
// trial of `study`, extracted with options.features, and the forests learn only the rows listed in
// `trials` (e.g. every trial but one participant's). The same model as trainLiveModel on a copy
// of the study holding just those trials, without copying any signal.
LiveModel trainLiveModel(const Study& study, const FeatureMatrix& features,
                         const std::vector<int>& trials, const LiveTrainOptions& options,
                         Progress* progress = nullptr);

struct LiveOptions {
  SegmenterOptions segmenter;
  double windowSeconds = 0;      // features over the last this many seconds; 0 = the whole touch
  double minTouchSeconds = 0.2;  // no probabilities before the touch is this long
  int updateEvery = 1;           // recompute every N frames of a touch (1 = every frame)
  double alpha = 1.0;            // alpha of docs/method.md#fusion; < 1 needs canFuse()
  int64_t maxTouchFrames = 0;    // memory bound for very long touches; 0 = 120 s at the model rate
};

// The ranges LiveRecognizer accepts (the command line checks the same): values outside them, nan
// or inf, are refused with an InputError naming the option.
struct LiveLimits {
  static constexpr double minOffsetSeconds = 0.01, maxOffsetSeconds = 60;
  static constexpr double maxWindowSeconds = 3600;
  static constexpr double maxMinTouchSeconds = 3600;
  static constexpr int maxUpdateEvery = 1000000;
  static constexpr double minThreshold = 1e-6;
  static constexpr double maxPressureThreshold = 1e9, maxAccelThreshold = 1000;
  // The touch buffer, in frames and in values (frames x channels): about 1 GB of float32 at most.
  static constexpr int64_t maxTouchFrames = int64_t(1) << 26;
  static constexpr int64_t maxBufferValues = int64_t(1) << 28;
};
// Throws InputError naming the first option out of its range (as --offset, --window, ...).
void validateLiveOptions(const LiveOptions& options);

// The latest state, replaced as a whole on every update (so a GUI can copy it as a snapshot).
struct LiveEstimate {
  uint64_t frames = 0;  // frames pushed
  bool touching = false;
  int touchNumber = 0;      // 1-based count of touches seen (the current or last one)
  int64_t touchFrames = 0;  // frames in the current (or just finished) touch
  double touchSeconds = 0;
  bool final = false;  // the touch just ended: this is its decision over the whole touch
  bool valid = false;  // probabilities below are for the current/last touch
  std::vector<float> emotionProbabilities;  // direct P_E(RF)
  std::vector<float> fusedProbabilities;    // Eq. 2 at options.alpha (== direct when alpha = 1)
  std::vector<float> gestureProbabilities;  // empty without a gesture model
  int emotion = -1;                         // argmax of fusedProbabilities
  int gesture = -1;
  double activity = 0;  // segmenter activity of the last frame
  // With a final decision: the true labels most of the touch's frames carried (a labelled
  // stream, docs/live.md "True labels"); empty when they carried none.
  std::optional<FrameTruth> truth;
};

class LiveRecognizer {
 public:
  LiveRecognizer(std::shared_ptr<const LiveModel> model, LiveOptions options = {});

  // Consumes one Samples frame (others are ignored). Returns true when the probabilities were
  // recomputed (during a touch, or its final decision when it ends). Frames whose channel counts
  // do not match the model are counted in mismatchedFrames() and ignored.
  bool push(const Frame& frame);
  // The stream ended (EOF, an end-of-stream frame, or the session stopped): a touch still open
  // gets the decision an offset would have given it now. Returns true when it did (the estimate
  // is then final), false when no touch was open.
  bool finish();

  const LiveEstimate& estimate() const { return estimate_; }
  const LiveModel& model() const { return *model_; }
  const std::vector<float>& lastPressure() const { return lastPressure_; }
  const std::vector<float>& lastAccel() const { return lastAccel_; }
  uint64_t mismatchedFrames() const { return mismatched_; }
  const LiveOptions& options() const { return options_; }

  // Recomputes the probabilities from the last `frames` frames of the current touch buffer
  // (used by push; public for the benchmark).
  void recompute(int64_t firstFrame, int64_t endFrame);

 private:
  void appendFrame(const Frame& frame);
  bool decideTouch(const SegmenterEvent& offset);

  std::shared_ptr<const LiveModel> model_;
  LiveOptions options_;
  Segmenter segmenter_;
  LiveEstimate estimate_;
  // Recent frames (ring of `capacity_` rows), indexed by the segmenter's frame count.
  SignalMatrix pressureRing_, accelRing_;
  std::vector<std::optional<FrameTruth>> truthRing_;
  int64_t capacity_ = 0;
  Study scratch_;  // one-trial study handed to extractFeatures (reused: no per-frame allocation)
  std::vector<float> lastPressure_, lastAccel_;
  uint64_t mismatched_ = 0;
  int64_t sinceUpdate_ = 0;
};

// Accuracy when only the first fraction of each gesture has been seen ("how early can it tell?"):
// stratified k-fold on the emotion labels; forests trained on whole training trials (what a live
// session uses), tested on the first ceil(f * T) samples of each held-out trial.
struct EarlyRecognitionOptions {
  std::vector<double> fractions = {0.1, 0.25, 0.5, 0.75, 1.0};
  int folds = 10;
  uint64_t seed = 1;
  ForestOptions forest;
  FeatureOptions features;
  bool gesture = true;
};
struct EarlyRecognitionResult {
  std::vector<double> fractions;
  std::vector<double> emotionAccuracy;          // per fraction
  std::vector<double> gestureAccuracy;          // per fraction (empty without gestures)
  std::vector<double> meanSecondsSeen;          // mean prefix duration per fraction
  double emotionChance = 0, gestureChance = 0;  // 1 / classes
  int samples = 0;
};
EarlyRecognitionResult earlyRecognition(const Study& study, const EarlyRecognitionOptions& options,
                                        Progress* progress = nullptr);
// The same with the features of the whole trials computed beforehand (`fullFeatures` =
// extractFeatures(study, options.features), e.g. shared with trainLiveModel): only the prefixes'
// features are extracted. Same result.
EarlyRecognitionResult earlyRecognition(const Study& study, const EarlyRecognitionOptions& options,
                                        const FeatureMatrix& fullFeatures,
                                        Progress* progress = nullptr);

// Features of the first ceil(f * T) samples (trialPrefix) of every trial, for each fraction f in
// `fractions` (clamped to [0, 1]): one matrix per fraction, one row per trial in study.trials
// order, equal to extractFeatures on a study of those prefixes. Computed trial by trial on a thread
// pool (options.threads), so only a few prefixes are copied at a time. Fractions >= 1 are the whole
// trials: `fullFeatures` when given, else extracted.
std::vector<FeatureMatrix> prefixFeatures(const Study& study, const std::vector<double>& fractions,
                                          const FeatureOptions& options,
                                          const FeatureMatrix* fullFeatures = nullptr);

// The first `samples` samples of a trial (at least 1).
Trial trialPrefix(const Trial& trial, int64_t samples);

}  // namespace ta
