#include "core/live/recognizer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "core/evaluation/fusion.hpp"
#include "core/live/truth.hpp"
#include "core/thread_pool.hpp"

namespace ta {

namespace {

// Features are computed per update on one short trial: threading would only add overhead.
FeatureOptions singleThreaded(FeatureOptions f) {
  f.threads = 1;
  return f;
}

template <typename Vec>
int argmax(const Vec& v) {
  int best = -1;
  for (int i = 0; i < int(v.size()); ++i)
    if (best < 0 || v[size_t(i)] > v[size_t(best)]) best = i;
  return best;
}

}  // namespace

LiveModel trainLiveModel(const Study& study, const LiveTrainOptions& options, Progress* progress) {
  if (study.emotions.empty()) throw InputError(study.name, "the study has no emotion labels");
  std::vector<int> all(study.trials.size());
  std::iota(all.begin(), all.end(), 0);
  return trainLiveModel(study, extractFeatures(study, options.features), all, options, progress);
}

LiveModel trainLiveModel(const Study& study, const FeatureMatrix& features,
                         const std::vector<int>& trials, const LiveTrainOptions& options,
                         Progress* progress) {
  if (study.emotions.empty()) throw InputError(study.name, "the study has no emotion labels");
  const int n = int(study.trials.size());
  if (features.rows() != n)
    throw std::invalid_argument("trainLiveModel: " + std::to_string(features.rows()) +
                                " feature rows for " + std::to_string(n) + " trials");
  for (int t : trials)
    if (t < 0 || t >= n)
      throw std::invalid_argument("trainLiveModel: trial index " + std::to_string(t) +
                                  " out of range");
  LiveModel model;
  model.layout = study.layout;
  model.emotions = study.emotions;
  model.emotionsOnAffectGrid = study.emotionsOnAffectGrid;
  model.features = options.features;
  model.sampleRate = study.nominalSampleRate > 0 ? study.nominalSampleRate
                     : trials.empty()            ? 0
                                                 : study.trials[size_t(trials.front())].sampleRate;
  if (!(model.sampleRate > 0)) throw InputError(study.name, "a sample rate > 0");

  auto trainOn = [&](bool gesture) {
    std::vector<int> rows, labels, groups;
    for (int i : trials) {
      const Trial& t = study.trials[size_t(i)];
      const int label = gesture ? t.gesture : t.emotion;
      if (label < 0) continue;
      rows.push_back(i);
      labels.push_back(label);
      groups.push_back(t.participant);
    }
    if (rows.empty())
      throw InputError(study.name, gesture ? "trials with gesture labels" : "trials with emotions");
    FeatureMatrix sub(Eigen::Index(rows.size()), features.cols());
    for (size_t r = 0; r < rows.size(); ++r)
      sub.row(Eigen::Index(r)) = features.row(rows[r]);
    const int classes = gesture ? int(study.gestures.size()) : int(study.emotions.size());
    return TrainedModel::fit(sub, labels, classes, groups, options.learner, options.forest,
                             progress);
  };
  model.emotion = trainOn(false);
  if (options.gesture && !study.gestures.empty()) {
    model.gestures = study.gestures;
    model.gesture = trainOn(true);
    if (!study.survey.empty()) {
      try {
        model.emotionGivenGesture = surveyPriors(study).emotionGivenGesture;
      } catch (const InputError&) {
        model.emotionGivenGesture.resize(0, 0);  // a survey that does not fit: no fusion
      }
    }
  }
  const std::string learner = options.learner.isForest()
                                  ? std::to_string(options.forest.trees) + " trees"
                                  : model.emotion.describe();
  model.description = "trained on " + study.name + " (" + std::to_string(trials.size()) +
                      " trials, " + learner + ", seed " + std::to_string(options.forest.seed) + ")";
  return model;
}

namespace {

// `value` must be finite and in [lo, hi].
void requireIn(const char* option, double value, double lo, double hi, const char* unit = "") {
  if (std::isfinite(value) && value >= lo && value <= hi) return;
  throw InputError(option, "expected a number in " + messageNumber(lo) + ".." + messageNumber(hi) +
                               unit + ", got " + messageNumber(value));
}

}  // namespace

void validateLiveOptions(const LiveOptions& o) {
  using L = LiveLimits;
  requireIn("--offset", o.segmenter.offsetSeconds, L::minOffsetSeconds, L::maxOffsetSeconds, " s");
  requireIn("--pressure-threshold", o.segmenter.pressureThreshold, L::minThreshold,
            L::maxPressureThreshold);
  requireIn("--accel-threshold", o.segmenter.accelThreshold, L::minThreshold, L::maxAccelThreshold,
            " g");
  requireIn("--window", o.windowSeconds, 0, L::maxWindowSeconds, " s");
  requireIn("--min-touch", o.minTouchSeconds, 0, L::maxMinTouchSeconds, " s");
  requireIn("--alpha", o.alpha, 0, 1);
  requireIn("--update-every", o.updateEvery, 1, L::maxUpdateEvery);
  requireIn("maxTouchFrames", double(o.maxTouchFrames), 0, double(L::maxTouchFrames));
  const SegmenterOptions& s = o.segmenter;
  for (const double v :
       {s.onLevel, s.offLevel, s.onsetSeconds, s.baselineSeconds, s.accelBaselineSeconds})
    if (!std::isfinite(v) || v < 0)
      throw InputError("segmenter", "expected finite, non-negative levels and times");
}

LiveRecognizer::LiveRecognizer(std::shared_ptr<const LiveModel> model, LiveOptions options)
    : model_(std::move(model)), options_(options), segmenter_(options.segmenter) {
  if (!model_) throw std::invalid_argument("LiveRecognizer: no model");
  validateLiveOptions(options_);
  const double rate = model_->sampleRate;
  if (!std::isfinite(rate) || rate <= 0 || rate > 1e6)
    throw InputError(model_->description,
                     "expected a sample rate in (0, 1e6] Hz, got " + messageNumber(rate));
  const int64_t maxTouch =
      options_.maxTouchFrames > 0 ? options_.maxTouchFrames : int64_t(std::ceil(120 * rate));
  // Room for the quiet tail the segmenter waits through before it reports the offset.
  capacity_ = maxTouch + int64_t(std::ceil(options_.segmenter.offsetSeconds * rate)) + 16;
  const int np = model_->layout.channelCount();
  if (capacity_ * (np + 3) > LiveLimits::maxBufferValues)
    throw InputError("live", "a touch buffer of " + std::to_string(capacity_) + " frames of " +
                                 std::to_string(np) + " channels is too large (at most " +
                                 std::to_string(LiveLimits::maxBufferValues) + " values)");
  pressureRing_.setZero(capacity_, np);
  accelRing_.setZero(capacity_, 3);
  truthRing_.assign(size_t(capacity_), std::nullopt);
  scratch_.layout = model_->layout;
  scratch_.emotions = model_->emotions;
  scratch_.gestures = model_->gestures;
  scratch_.trials.resize(1);
  scratch_.trials[0].sampleRate = rate;
  scratch_.nominalSampleRate = rate;
  options_.updateEvery = std::max(1, options_.updateEvery);
}

void LiveRecognizer::appendFrame(const Frame& frame) {
  const int64_t row = segmenter_.frames() % capacity_;
  const int np = int(frame.pressure.size());
  for (int c = 0; c < np; ++c)
    pressureRing_(row, c) = frame.pressure[size_t(c)];
  for (int i = 0; i < 3; ++i)
    accelRing_(row, i) = i < int(frame.accel.size()) ? frame.accel[size_t(i)] : 0.0f;
  truthRing_[size_t(row)] = frame.truth;
  lastPressure_ = frame.pressure;
  lastAccel_ = frame.accel;
}

void LiveRecognizer::recompute(int64_t firstFrame, int64_t endFrame) {
  const double rate = model_->sampleRate;
  if (options_.windowSeconds > 0)
    firstFrame =
        std::max(firstFrame, endFrame - int64_t(std::llround(options_.windowSeconds * rate)));
  // Only the last capacity_ frames are still in the ring.
  firstFrame = std::max(firstFrame, segmenter_.frames() - capacity_);
  const int64_t n = endFrame - firstFrame;
  if (n <= 0) return;
  Trial& t = scratch_.trials[0];
  const int np = model_->layout.channelCount();
  t.pressure.resize(n, np);
  t.accel.resize(model_->layout.hasAccelerometer ? n : 0, 3);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t row = (firstFrame + i) % capacity_;
    t.pressure.row(i) = pressureRing_.row(row);
    if (model_->layout.hasAccelerometer) t.accel.row(i) = accelRing_.row(row);
  }
  const FeatureMatrix x = extractFeatures(scratch_, singleThreaded(model_->features));

  LiveEstimate& e = estimate_;
  const Eigen::MatrixXf pe = model_->emotion.predictProbabilities(x);
  e.emotionProbabilities.assign(pe.data(), pe.data() + pe.size());
  e.fusedProbabilities = e.emotionProbabilities;
  e.gestureProbabilities.clear();
  e.gesture = -1;
  if (model_->hasGesture()) {
    const Eigen::MatrixXf pg = model_->gesture->predictProbabilities(x);
    e.gestureProbabilities.assign(pg.data(), pg.data() + pg.size());
    e.gesture = argmax(e.gestureProbabilities);
    if (options_.alpha < 1 && model_->canFuse()) {
      const Eigen::MatrixXf fromG = affectFromGestures(pg, model_->emotionGivenGesture);
      const float a = float(std::clamp(options_.alpha, 0.0, 1.0));
      for (int i = 0; i < int(e.fusedProbabilities.size()); ++i)
        e.fusedProbabilities[size_t(i)] = a * pe(0, i) + (1 - a) * fromG(0, i);
    }
  }
  e.emotion = argmax(e.fusedProbabilities);
  e.valid = true;
}

bool LiveRecognizer::push(const Frame& frame) {
  if (frame.type != FrameType::Samples) return false;
  const int np = model_->layout.channelCount();
  const size_t na = model_->layout.hasAccelerometer ? 3 : 0;
  if (int(frame.pressure.size()) != np || frame.accel.size() != na) {
    ++mismatched_;
    return false;
  }
  appendFrame(frame);
  const int64_t index = segmenter_.frames();
  const SegmenterEvent ev = segmenter_.push(frame.pressure.data(), np, frame.accel.data(), int(na),
                                            double(frame.timestampUs) * 1e-6);
  LiveEstimate& e = estimate_;
  const double rate = model_->sampleRate;
  e.frames = uint64_t(segmenter_.frames());
  e.activity = segmenter_.activity();
  e.final = false;
  if (ev.kind == SegmenterEvent::Onset) {
    ++e.touchNumber;
    e.valid = false;
    e.emotion = e.gesture = -1;
    e.emotionProbabilities.clear();
    e.fusedProbabilities.clear();
    e.gestureProbabilities.clear();
    e.truth.reset();
    sinceUpdate_ = 0;
  }
  if (ev.kind == SegmenterEvent::Offset) return decideTouch(ev);
  e.touching = segmenter_.touching();
  if (!e.touching) return false;
  const int64_t start = segmenter_.touchStart();
  e.touchFrames = index - start + 1;
  e.touchSeconds = double(e.touchFrames) / rate;
  if (e.touchSeconds < options_.minTouchSeconds) return false;
  if (++sinceUpdate_ < options_.updateEvery && e.valid) return false;
  sinceUpdate_ = 0;
  recompute(start, index + 1);
  return true;
}

bool LiveRecognizer::decideTouch(const SegmenterEvent& offset) {
  LiveEstimate& e = estimate_;
  e.touching = false;
  e.final = true;
  e.touchFrames = offset.endFrame - offset.startFrame + 1;
  e.touchSeconds = double(e.touchFrames) / model_->sampleRate;
  if (e.touchSeconds >= options_.minTouchSeconds) recompute(offset.startFrame, offset.endFrame + 1);
  TruthVotes votes;  // over the frames still in the ring
  for (int64_t i = std::max(offset.startFrame, segmenter_.frames() - capacity_);
       i <= offset.endFrame; ++i)
    votes.add(truthRing_[size_t(i % capacity_)]);
  e.truth = votes.winner();
  return true;
}

bool LiveRecognizer::finish() {
  const SegmenterEvent ev = segmenter_.finish();
  if (ev.kind != SegmenterEvent::Offset) return false;
  return decideTouch(ev);
}

Trial trialPrefix(const Trial& trial, int64_t samples) {
  samples = std::clamp<int64_t>(samples, 1, std::max<int64_t>(1, trial.samples()));
  Trial t;
  t.id = trial.id;
  t.participant = trial.participant;
  t.emotion = trial.emotion;
  t.gesture = trial.gesture;
  t.sampleRate = trial.sampleRate;
  t.conditions = trial.conditions;
  t.pressure = trial.pressure.topRows(std::min<int64_t>(samples, trial.pressure.rows()));
  t.accel = trial.accel.topRows(std::min<int64_t>(samples, trial.accel.rows()));
  return t;
}

namespace {

// trialPrefix's length for a fraction in [0, 1] (before its clamping to [1, T]).
int64_t prefixLength(const Trial& t, double fraction) {
  return int64_t(std::ceil(fraction * double(t.samples())));
}

// The duration of trialPrefix(t, prefixLength(t, fraction)), without copying the signals.
double prefixSeconds(const Trial& t, double fraction) {
  if (fraction >= 1.0) return t.duration();
  const int64_t samples =
      std::clamp<int64_t>(prefixLength(t, fraction), 1, std::max<int64_t>(1, t.samples()));
  const int64_t rows = std::min<int64_t>(samples, t.pressure.rows());
  return t.sampleRate > 0 ? double(rows) / t.sampleRate : 0.0;
}

}  // namespace

std::vector<FeatureMatrix> prefixFeatures(const Study& study, const std::vector<double>& fractions,
                                          const FeatureOptions& options,
                                          const FeatureMatrix* fullFeatures) {
  const int64_t n = int64_t(study.trials.size());
  if (fullFeatures && fullFeatures->rows() != n)
    throw std::invalid_argument("prefixFeatures: " + std::to_string(fullFeatures->rows()) +
                                " feature rows for " + std::to_string(n) + " trials");
  std::vector<FeatureMatrix> out(fractions.size());
  std::vector<size_t> partial;  // fractions < 1, computed below
  std::vector<double> partialFraction;
  for (size_t f = 0; f < fractions.size(); ++f) {
    const double frac = std::clamp(fractions[f], 0.0, 1.0);
    if (frac < 1.0) {
      partial.push_back(f);
      partialFraction.push_back(frac);
    }
  }
  if (partial.size() < fractions.size()) {
    FeatureMatrix owned;
    if (!fullFeatures) owned = extractFeatures(study, options);
    const FeatureMatrix& whole = fullFeatures ? *fullFeatures : owned;
    for (size_t f = 0; f < fractions.size(); ++f)
      if (std::find(partial.begin(), partial.end(), f) == partial.end()) out[f] = whole;
  }
  if (partial.empty()) return out;

  // A study without trials has the same layout and vocabularies: its (empty) features give the
  // column count, and each worker's copy holds the prefixes of one block of trials at a time.
  Study base;
  base.name = study.name;
  base.layout = study.layout;
  base.emotions = study.emotions;
  base.gestures = study.gestures;
  base.nominalSampleRate = study.nominalSampleRate;
  const Eigen::Index p = extractFeatures(base, options).cols();
  for (size_t f : partial)
    out[f].resize(n, p);
  if (n == 0) return out;

  // Longest trials first, so the threads finish together (as extractFeatures orders them).
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return study.trials[size_t(a)].samples() > study.trials[size_t(b)].samples();
  });
  const int64_t block = 8;  // trials per work item (x the partial fractions' prefixes)
  const int64_t items = (n + block - 1) / block;
  ThreadPool pool(int(std::min<int64_t>(ThreadPool::resolveThreads(options.threads), items)));
  std::vector<Study> scratch(size_t(pool.threadCount()), base);
  FeatureOptions inner = options;
  inner.threads = 1;  // the pool is already parallel over blocks
  pool.parallelFor(items, [&](int64_t item, int worker) {
    Study& s = scratch[size_t(worker)];
    s.trials.clear();
    const int64_t end = std::min(n, (item + 1) * block);
    for (int64_t j = item * block; j < end; ++j) {
      const Trial& t = study.trials[size_t(order[size_t(j)])];
      for (double frac : partialFraction)
        s.trials.push_back(trialPrefix(t, prefixLength(t, frac)));
    }
    const FeatureMatrix x = extractFeatures(s, inner);
    Eigen::Index r = 0;
    for (int64_t j = item * block; j < end; ++j)
      for (size_t f : partial)
        out[f].row(order[size_t(j)]) = x.row(r++);
  });
  return out;
}

EarlyRecognitionResult earlyRecognition(const Study& study, const EarlyRecognitionOptions& options,
                                        Progress* progress) {
  if (study.emotions.empty()) throw InputError(study.name, "the study has no emotion labels");
  return earlyRecognition(study, options, extractFeatures(study, options.features), progress);
}

EarlyRecognitionResult earlyRecognition(const Study& study, const EarlyRecognitionOptions& options,
                                        const FeatureMatrix& fullFeatures, Progress* progress) {
  if (study.emotions.empty()) throw InputError(study.name, "the study has no emotion labels");
  const int n = int(study.trials.size());
  if (fullFeatures.rows() != n)
    throw std::invalid_argument("earlyRecognition: " + std::to_string(fullFeatures.rows()) +
                                " feature rows for " + std::to_string(n) + " trials");
  const bool gestures = options.gesture && !study.gestures.empty();
  EarlyRecognitionResult r;
  r.fractions = options.fractions;
  r.samples = n;
  r.emotionChance = 1.0 / double(study.emotions.size());
  r.gestureChance = gestures ? 1.0 / double(study.gestures.size()) : 0;
  const int nf = int(options.fractions.size());

  const std::vector<FeatureMatrix> prefix =
      prefixFeatures(study, options.fractions, options.features, &fullFeatures);
  r.meanSecondsSeen.assign(size_t(nf), 0);
  for (int f = 0; f < nf; ++f) {
    const double frac = std::clamp(options.fractions[size_t(f)], 0.0, 1.0);
    for (const Trial& t : study.trials)
      r.meanSecondsSeen[size_t(f)] += prefixSeconds(t, frac);
    r.meanSecondsSeen[size_t(f)] /= std::max(1, n);
  }

  std::vector<int> emotion(static_cast<size_t>(n), -1), gesture(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    emotion[size_t(i)] = study.trials[size_t(i)].emotion;
    gesture[size_t(i)] = study.trials[size_t(i)].gesture;
  }
  const std::vector<int> folds = stratifiedFolds(emotion, options.folds, options.seed);
  if (progress)
    progress->addTotal(int64_t(options.folds) * options.forest.trees * (gestures ? 2 : 1));
  // One pool for every forest and every prediction of the CV, and the labelled rows' columns
  // sorted once for every fold's forests.
  ThreadPool pool(options.forest.threads);
  const Eigen::Index p = fullFeatures.cols();
  std::vector<int> labelled;
  for (int i = 0; i < n; ++i)
    if (emotion[size_t(i)] >= 0 || (gestures && gesture[size_t(i)] >= 0)) labelled.push_back(i);
  const SortedColumns sorted(fullFeatures, labelled);
  std::vector<int64_t> correctE(size_t(nf), 0), correctG(size_t(nf), 0);
  int64_t testedE = 0, testedG = 0;
  for (int k = 0; k < options.folds; ++k) {
    for (bool isGesture : {false, true}) {
      if (isGesture && !gestures) continue;
      const std::vector<int>& labels = isGesture ? gesture : emotion;
      std::vector<int> trainRows, trainLabels, testRows;
      for (int i = 0; i < n; ++i) {
        if (labels[size_t(i)] < 0) continue;
        (folds[size_t(i)] == k ? testRows : trainRows).push_back(i);
        if (folds[size_t(i)] != k) trainLabels.push_back(labels[size_t(i)]);
      }
      if (testRows.empty() || trainRows.empty()) continue;
      (isGesture ? testedG : testedE) += int64_t(testRows.size());
      // The held-out trials at every fraction, voted on by each tree as it is grown.
      const Eigen::Index m = Eigen::Index(testRows.size());
      FeatureMatrix xs(m * nf, p);
      for (int f = 0; f < nf; ++f)
        for (Eigen::Index r2 = 0; r2 < m; ++r2)
          xs.row(f * m + r2) = prefix[size_t(f)].row(testRows[size_t(r2)]);
      const int classes = isGesture ? int(study.gestures.size()) : int(study.emotions.size());
      HeldOutForest forest(sorted, trainRows, trainLabels, classes, options.forest, std::move(xs));
      // A few blocks of trees a thread, so that the threads finish together.
      const int trees = options.forest.trees;
      const int blocks = std::clamp(4 * pool.threadCount(), 1, std::max(1, trees));
      pool.parallelFor(blocks, [&](int64_t b, int) {
        forest.growTrees(int(b * trees / blocks), int((b + 1) * trees / blocks), progress);
      });
      const Eigen::MatrixXi& votes = forest.counts();
      for (int f = 0; f < nf; ++f)
        for (Eigen::Index r2 = 0; r2 < m; ++r2) {
          int best = 0;  // Forest::predict's argmax: ties go to the lowest class
          for (int c = 1; c < votes.cols(); ++c)
            if (votes(f * m + r2, c) > votes(f * m + r2, best)) best = c;
          if (best == labels[size_t(testRows[size_t(r2)])])
            ++(isGesture ? correctG : correctE)[size_t(f)];
        }
    }
  }
  for (int f = 0; f < nf; ++f) {
    r.emotionAccuracy.push_back(testedE ? double(correctE[size_t(f)]) / double(testedE) : 0);
    if (gestures)
      r.gestureAccuracy.push_back(testedG ? double(correctG[size_t(f)]) / double(testedG) : 0);
  }
  return r;
}

}  // namespace ta
