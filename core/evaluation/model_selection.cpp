#include "core/evaluation/model_selection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "core/progress.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

std::string cacheKey(const PipelineConfig& c) {
  std::ostringstream s;
  s << int(c.features) << "/" << c.windowSeconds << "/" << c.hopSeconds;
  return s.str();
}

double effectiveHop(const PipelineConfig& c) {
  return c.hopSeconds > 0 ? c.hopSeconds : c.windowSeconds / 2;
}

// Runs fold(i, threads) for i in [0, n): a forest-only pipeline one fold after another, each on
// all the threads (the forest parallelises inside and its result does not depend on them); other
// learners' folds in parallel, each on one thread.
void forEachFold(const PipelineConfig& c, int64_t n, int threads,
                 const std::function<void(int64_t, int)>& fold) {
  const bool forestOnly =
      c.learners.size() == 1 && c.learners[0] == LearnerKind::Forest && !c.temporal;
  if (forestOnly) {
    for (int64_t i = 0; i < n; ++i)
      fold(i, threads);
    return;
  }
  ThreadPool pool(ThreadPool::resolveThreads(threads));
  pool.parallelFor(n, [&](int64_t i, int) { fold(i, 1); });
}

}  // namespace

int PipelineConfig::mtryFor(int featureCount) const {
  const int m = int(std::lround(mtryFactor * std::sqrt(double(featureCount))));
  return std::clamp(m, 1, std::max(1, featureCount));
}

std::string PipelineConfig::describe() const {
  std::ostringstream s;
  if (learners.empty() && temporal) {
    s << "raw frames, " << describeRocket(rocket);
    return s.str();
  }
  s << featureSetName(features) << ", ";
  if (windowSeconds > 0)
    s << windowSeconds << " s windows (" << effectiveHop(*this) << " s hop), ";
  else
    s << "whole trials, ";
  const bool forestOnly = learners.size() == 1 && learners[0] == LearnerKind::Forest && !temporal;
  if (forestOnly) {
    s << trees << " trees, mtry " << mtryFactor << " x sqrt(p)";
    return s.str();
  }
  for (size_t i = 0; i < learners.size(); ++i) {
    s << (i ? " + " : "") << learnerName(learners[i]);
    const std::string p = learners[i] == LearnerKind::Forest
                              ? std::to_string(trees) + " trees, mtry " +
                                    std::to_string(mtryFactor).substr(0, 3) + " x sqrt(p)"
                              : params.describe(learners[i]);
    s << " (" << p << ")";
  }
  if (temporal) s << " + " << describeRocket(rocket);
  return s.str();
}

WindowedFeatures windowedFeatures(const Study& study, FeatureSet set, double windowSeconds,
                                  double hopSeconds, const FeatureOptions& base) {
  FeatureOptions options = base;
  options.set = set;
  WindowedFeatures out;
  out.rowsOfTrial.resize(study.trials.size());
  if (windowSeconds <= 0) {
    out.x = extractFeatures(study, options);
    for (size_t i = 0; i < study.trials.size(); ++i) {
      out.trialOfRow.push_back(int(i));
      out.rowsOfTrial[i] = {int(i)};
    }
    out.names = featureNames(study, options);
    return out;
  }
  // Windows become trials of a scratch study sharing the layout, so every feature set applies.
  Study windows;
  windows.layout = study.layout;
  windows.gestures = study.gestures;
  windows.emotions = study.emotions;
  windows.participants = study.participants;
  const double hop = hopSeconds > 0 ? hopSeconds : windowSeconds / 2;
  for (size_t i = 0; i < study.trials.size(); ++i) {
    const Trial& t = study.trials[i];
    const int64_t T = t.samples();
    const int64_t w = std::max<int64_t>(2, std::llround(windowSeconds * t.sampleRate));
    const int64_t h = std::max<int64_t>(1, std::llround(hop * t.sampleRate));
    std::vector<int64_t> starts;
    if (T <= w) {
      starts.push_back(0);  // a trial shorter than one window is one (shorter) window
    } else {
      for (int64_t s = 0; s + w <= T; s += h)
        starts.push_back(s);
    }
    for (int64_t s : starts) {
      Trial win;
      win.id = t.id + "@" + std::to_string(s);
      win.participant = t.participant;
      win.gesture = t.gesture;
      win.emotion = t.emotion;
      win.sampleRate = t.sampleRate;
      const int64_t len = std::min(w, T - s);
      win.pressure = t.pressure.middleRows(s, len);
      if (t.accel.rows() == T) win.accel = t.accel.middleRows(s, len);
      out.rowsOfTrial[i].push_back(int(windows.trials.size()));
      out.trialOfRow.push_back(int(i));
      windows.trials.push_back(std::move(win));
    }
  }
  out.x = extractFeatures(windows, options);
  out.names = featureNames(windows, options);
  return out;
}

const WindowedFeatures& FeatureCache::get(const PipelineConfig& config) {
  const std::string key = cacheKey(config);
  std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = cache_[key];
  if (!slot)
    slot = std::make_unique<WindowedFeatures>(windowedFeatures(
        study_, config.features, config.windowSeconds, effectiveHop(config), base_));
  if (config.temporal) {
    if (!haveSeries_) series_ = studyChannels(study_, 0);
    haveSeries_ = true;
    slot->series = &series_;
  }
  return *slot;
}

namespace {

// The members of config.learners on the feature rows: the mean over members of each window's
// probabilities, then the mean over each test trial's windows.
Eigen::MatrixXf windowMembersPredict(const WindowedFeatures& features,
                                     const std::vector<int>& labels, int classCount,
                                     const std::vector<int>& trainTrials,
                                     const std::vector<int>& testTrials,
                                     const PipelineConfig& config, uint64_t seed, int threads,
                                     Progress* progress) {
  std::vector<int> trainRows, testRows, rowLabels;
  for (int t : trainTrials)
    for (int r : features.rowsOfTrial.at(size_t(t))) {
      trainRows.push_back(r);
      rowLabels.push_back(labels.at(size_t(t)));
    }
  for (int t : testTrials)
    for (int r : features.rowsOfTrial.at(size_t(t)))
      testRows.push_back(r);
  if (trainRows.empty()) throw std::invalid_argument("trainAndPredict: no training trials");
  const int p = int(features.x.cols());
  FeatureMatrix xTrain(Eigen::Index(trainRows.size()), p), xTest(Eigen::Index(testRows.size()), p);
  for (size_t i = 0; i < trainRows.size(); ++i)
    xTrain.row(Eigen::Index(i)) = features.x.row(trainRows[i]);
  for (size_t i = 0; i < testRows.size(); ++i)
    xTest.row(Eigen::Index(i)) = features.x.row(testRows[i]);

  ForestOptions fo;
  fo.trees = config.trees;
  fo.mtry = config.mtryFor(p);
  fo.seed = seed;
  fo.threads = threads;
  Eigen::MatrixXf windowProb = Eigen::MatrixXf::Zero(xTest.rows(), classCount);
  for (LearnerKind kind : config.learners) {
    if (kind == LearnerKind::Forest) {
      Forest forest;
      forest.train(xTrain, rowLabels, classCount, fo, progress);
      if (!testRows.empty()) windowProb += forest.predictProbabilities(xTest);
    } else {
      // One thread: the same result for any thread count (the folds run in parallel instead).
      auto learner = makeLearner(kind, config.params, fo, seed, 1);
      learner->fit(xTrain, rowLabels, classCount);
      if (!testRows.empty()) windowProb += learner->predictProbabilities(xTest);
      if (progress) progress->advance(config.trees);
    }
  }
  if (config.learners.size() > 1) windowProb /= float(config.learners.size());

  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(Eigen::Index(testTrials.size()), classCount);
  size_t row = 0;
  for (size_t i = 0; i < testTrials.size(); ++i) {
    const size_t n = features.rowsOfTrial[size_t(testTrials[i])].size();
    for (size_t k = 0; k < n; ++k)
      out.row(Eigen::Index(i)) += windowProb.row(Eigen::Index(row++));
    if (n > 0) out.row(Eigen::Index(i)) /= float(n);
  }
  return out;
}

}  // namespace

Eigen::MatrixXf trainAndPredict(const WindowedFeatures& features, const std::vector<int>& labels,
                                int classCount, const std::vector<int>& trainTrials,
                                const std::vector<int>& testTrials, const PipelineConfig& config,
                                uint64_t seed, int threads, Progress* progress) {
  if (!config.temporal)
    return windowMembersPredict(features, labels, classCount, trainTrials, testTrials, config, seed,
                                threads, progress);
  if (!features.series)
    throw std::invalid_argument("trainAndPredict: the temporal model needs the frame channels");
  const Eigen::MatrixXf temporal = temporalTrainAndPredict(
      *features.series, labels, classCount, trainTrials, testTrials, config.rocket, seed, threads);
  if (progress) progress->advance(config.trees);
  if (config.learners.empty()) return temporal;
  const float others = float(config.learners.size());
  const Eigen::MatrixXf windows = windowMembersPredict(features, labels, classCount, trainTrials,
                                                       testTrials, config, seed, threads, progress);
  return (windows * others + temporal) / (others + 1);
}

ModelSelection selectModel(const Study& study, const std::vector<int>& labels, int classCount,
                           const std::vector<int>& trainTrials,
                           const ModelSelectionOptions& options, FeatureCache& cache,
                           Progress* progress) {
  std::set<int> participantSet;
  for (int t : trainTrials)
    participantSet.insert(study.trials.at(size_t(t)).participant);
  if (participantSet.size() < 2)
    throw std::invalid_argument("selectModel: needs at least 2 training participants");
  const std::vector<int> participants(participantSet.begin(), participantSet.end());

  ModelSelection result;
  for (FeatureSet set : options.featureSets)
    for (double w : options.windowSeconds)
      for (int trees : options.forestGrid ? options.trees : std::vector<int>{})
        for (double m : options.mtryFactors) {
          PipelineConfig c;
          c.features = set;
          c.windowSeconds = w;
          c.trees = trees;
          c.mtryFactor = m;
          result.candidates.push_back({c, 0, {}});
        }
  for (FeatureSet set : options.featureSets)
    for (double w : options.windowSeconds)
      for (const ModelSelectionOptions::Extra& extra : options.extras) {
        PipelineConfig c;
        c.features = set;
        c.windowSeconds = w;
        c.trees = options.trees.empty() ? 300 : options.trees.front();
        c.mtryFactor = options.mtryFactors.empty() ? 1.0 : options.mtryFactors.back();
        c.learners = extra.learners;
        c.params = extra.params;
        c.temporal = extra.temporal;
        c.rocket = extra.rocket;
        const bool framesOnly = c.learners.empty();  // the same candidate for every set/window
        if (framesOnly &&
            (set != options.featureSets.front() || w != options.windowSeconds.front()))
          continue;
        result.candidates.push_back({c, 0, {}});
      }
  if (progress) {
    int64_t total = 0;
    for (const auto& c : result.candidates)
      total += int64_t(c.config.trees) * int64_t(c.config.members()) * int64_t(participants.size());
    progress->addTotal(total);
  }
  for (CandidateScore& cand : result.candidates) {
    const WindowedFeatures& f = cache.get(cand.config);
    std::vector<std::vector<int>> inTrain(participants.size()), inTest(participants.size());
    for (size_t k = 0; k < participants.size(); ++k)
      for (int t : trainTrials)
        (study.trials[size_t(t)].participant == participants[k] ? inTest : inTrain)[k].push_back(t);
    std::vector<Eigen::MatrixXf> prob(participants.size());
    forEachFold(cand.config, int64_t(participants.size()), options.threads, [&](int64_t k, int th) {
      if (progress && progress->cancelled()) throw Cancelled();
      prob[size_t(k)] = trainAndPredict(f, labels, classCount, inTrain[size_t(k)],
                                        inTest[size_t(k)], cand.config, options.seed, th, progress);
    });
    int correct = 0, tested = 0;
    for (size_t k = 0; k < participants.size(); ++k) {
      int ok = 0;
      for (size_t i = 0; i < inTest[k].size(); ++i) {
        Eigen::Index best;
        prob[k].row(Eigen::Index(i)).maxCoeff(&best);
        ok += int(best) == labels[size_t(inTest[k][i])];
      }
      correct += ok;
      tested += int(inTest[k].size());
      cand.participantAccuracy.push_back(inTest[k].empty() ? NAN
                                                           : double(ok) / double(inTest[k].size()));
    }
    cand.accuracy = tested ? double(correct) / tested : 0;
    if (result.bestIndex < 0 ||
        cand.accuracy > result.candidates[size_t(result.bestIndex)].accuracy)
      result.bestIndex = int(&cand - result.candidates.data());
  }
  return result;
}

Evaluation summarizeEvaluation(const Study& study, const std::vector<std::string>& classes,
                               const std::vector<int>& labels, const std::vector<int>& trials,
                               const Eigen::MatrixXf& probabilities) {
  Evaluation e;
  e.classes = classes;
  e.trials = trials;
  e.probabilities = probabilities;
  const int k = int(classes.size());
  e.confusion = Eigen::MatrixXd::Zero(k, k);
  int correct = 0;
  for (size_t i = 0; i < trials.size(); ++i) {
    const Trial& t = study.trials[size_t(trials[i])];
    Eigen::Index best = 0;
    // argmax, ties: lowest class (maxCoeff returns the first maximum)
    probabilities.row(Eigen::Index(i)).maxCoeff(&best);
    const int truth = labels[size_t(trials[i])];
    e.truth.push_back(truth);
    e.decided.push_back(int(best));
    e.confusion(truth, best) += 1;
    const bool ok = truth == int(best);
    correct += ok;
    for (const auto& [name, value] : t.conditions) {
      auto& cell = e.byCondition[name][value];
      cell.first += ok;
      cell.second += 1;
    }
    auto& p = e.byParticipant[study.participants[size_t(t.participant)]];
    p.first += ok;
    p.second += 1;
  }
  e.accuracy = trials.empty() ? 0 : double(correct) / double(trials.size());
  for (int c = 0; c < k; ++c) {
    const double n = e.confusion.row(c).sum();
    e.recall.push_back(n > 0 ? e.confusion(c, c) / n : NAN);
  }
  return e;
}

Evaluation evaluateHeldOut(const Study& study, const std::vector<int>& labels,
                           const std::vector<std::string>& classes,
                           const std::vector<int>& testParticipants, const PipelineConfig& config,
                           FeatureCache& cache, uint64_t seed, int threads, Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<int> train, test;
  for (size_t i = 0; i < study.trials.size(); ++i) {
    const bool isTest = std::find(testParticipants.begin(), testParticipants.end(),
                                  study.trials[i].participant) != testParticipants.end();
    (isTest ? test : train).push_back(int(i));
  }
  if (test.empty())
    throw std::invalid_argument("evaluateHeldOut: no trials of the test participants");
  if (progress) progress->addTotal(int64_t(config.trees) * int64_t(config.members()));
  const Eigen::MatrixXf prob = trainAndPredict(cache.get(config), labels, int(classes.size()),
                                               train, test, config, seed, threads, progress);
  Evaluation e = summarizeEvaluation(study, classes, labels, test, prob);
  e.name = "held-out participants";
  e.config = config.describe();
  e.seconds = secondsSince(start);
  return e;
}

Evaluation evaluateLopo(const Study& study, const std::vector<int>& labels,
                        const std::vector<std::string>& classes, const PipelineConfig& config,
                        FeatureCache& cache, uint64_t seed, int threads, Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const WindowedFeatures& f = cache.get(config);
  std::vector<int> order;
  Eigen::MatrixXf all =
      Eigen::MatrixXf::Zero(Eigen::Index(study.trials.size()), Eigen::Index(classes.size()));
  if (progress)
    progress->addTotal(int64_t(config.trees) * int64_t(config.members()) *
                       int64_t(study.participants.size()));
  const size_t people = study.participants.size();
  std::vector<std::vector<int>> train(people), test(people);
  for (size_t i = 0; i < study.trials.size(); ++i)
    for (size_t p = 0; p < people; ++p)
      (study.trials[i].participant == int(p) ? test : train)[p].push_back(int(i));
  forEachFold(config, int64_t(people), threads, [&](int64_t p, int th) {
    if (test[size_t(p)].empty() || train[size_t(p)].empty()) return;
    const Eigen::MatrixXf prob = trainAndPredict(f, labels, int(classes.size()), train[size_t(p)],
                                                 test[size_t(p)], config, seed, th, progress);
    for (size_t i = 0; i < test[size_t(p)].size(); ++i)
      all.row(test[size_t(p)][i]) = prob.row(Eigen::Index(i));
  });
  for (size_t p = 0; p < people; ++p)
    if (!test[p].empty() && !train[p].empty())
      order.insert(order.end(), test[p].begin(), test[p].end());
  std::sort(order.begin(), order.end());
  Eigen::MatrixXf prob(Eigen::Index(order.size()), all.cols());
  for (size_t i = 0; i < order.size(); ++i)
    prob.row(Eigen::Index(i)) = all.row(order[i]);
  Evaluation e = summarizeEvaluation(study, classes, labels, order, prob);
  e.name = "leave-one-participant-out";
  e.config = config.describe();
  e.seconds = secondsSince(start);
  return e;
}

Evaluation evaluatePooled(const Study& study, const std::vector<int>& labels,
                          const std::vector<std::string>& classes, const PipelineConfig& config,
                          int folds, FeatureCache& cache, uint64_t seed, int threads,
                          Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const WindowedFeatures& f = cache.get(config);
  const std::vector<int> fold = stratifiedFolds(labels, folds, seed);
  Eigen::MatrixXf prob =
      Eigen::MatrixXf::Zero(Eigen::Index(study.trials.size()), Eigen::Index(classes.size()));
  if (progress) progress->addTotal(int64_t(config.trees) * int64_t(config.members()) * folds);
  const size_t foldCount = static_cast<size_t>(folds);
  std::vector<std::vector<int>> train(foldCount), test(foldCount);
  for (size_t i = 0; i < study.trials.size(); ++i)
    for (int k = 0; k < folds; ++k)
      (fold[i] == k ? test : train)[size_t(k)].push_back(int(i));
  forEachFold(config, folds, threads, [&](int64_t k, int th) {
    if (test[size_t(k)].empty() || train[size_t(k)].empty()) return;
    const Eigen::MatrixXf p = trainAndPredict(f, labels, int(classes.size()), train[size_t(k)],
                                              test[size_t(k)], config, seed, th, progress);
    for (size_t i = 0; i < test[size_t(k)].size(); ++i)
      prob.row(test[size_t(k)][i]) = p.row(Eigen::Index(i));
  });
  std::vector<int> all(study.trials.size());
  for (size_t i = 0; i < all.size(); ++i)
    all[i] = int(i);
  Evaluation e = summarizeEvaluation(study, classes, labels, all, prob);
  e.name = "pooled " + std::to_string(folds) + "-fold";
  e.config = config.describe();
  e.seconds = secondsSince(start);
  return e;
}

}  // namespace ta
