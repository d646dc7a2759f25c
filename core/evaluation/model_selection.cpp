#include "core/evaluation/model_selection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/evaluation/cv.hpp"
#include "core/error.hpp"

namespace ta {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string cacheKey(const PipelineConfig& c) {
  std::ostringstream s;
  s << int(c.features) << "/" << c.windowSeconds << "/" << c.hopSeconds;
  return s.str();
}

double effectiveHop(const PipelineConfig& c) {
  return c.hopSeconds > 0 ? c.hopSeconds : c.windowSeconds / 2;
}

}  // namespace

int PipelineConfig::mtryFor(int featureCount) const {
  const int m = int(std::lround(mtryFactor * std::sqrt(double(featureCount))));
  return std::clamp(m, 1, std::max(1, featureCount));
}

std::string PipelineConfig::describe() const {
  std::ostringstream s;
  s << featureSetName(features) << ", ";
  if (windowSeconds > 0)
    s << windowSeconds << " s windows (" << effectiveHop(*this) << " s hop), ";
  else
    s << "whole trials, ";
  s << trees << " trees, mtry " << mtryFactor << " x sqrt(p)";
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
  return *slot;
}

Eigen::MatrixXf trainAndPredict(const WindowedFeatures& features, const std::vector<int>& labels,
                                int classCount, const std::vector<int>& trainTrials,
                                const std::vector<int>& testTrials, const PipelineConfig& config,
                                uint64_t seed, int threads, Progress* progress) {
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
  Forest forest;
  forest.train(xTrain, rowLabels, classCount, fo, progress);
  const Eigen::MatrixXf windowProb =
      testRows.empty() ? Eigen::MatrixXf(0, classCount) : forest.predictProbabilities(xTest);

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
      for (int trees : options.trees)
        for (double m : options.mtryFactors) {
          PipelineConfig c;
          c.features = set;
          c.windowSeconds = w;
          c.trees = trees;
          c.mtryFactor = m;
          result.candidates.push_back({c, 0, {}});
        }
  if (progress) {
    int64_t total = 0;
    for (const auto& c : result.candidates)
      total += int64_t(c.config.trees) * participants.size();
    progress->addTotal(total);
  }
  for (CandidateScore& cand : result.candidates) {
    const WindowedFeatures& f = cache.get(cand.config);
    int correct = 0, tested = 0;
    for (int held : participants) {
      if (progress && progress->cancelled()) throw Cancelled();
      std::vector<int> inTrain, inTest;
      for (int t : trainTrials)
        (study.trials[size_t(t)].participant == held ? inTest : inTrain).push_back(t);
      const Eigen::MatrixXf prob =
          trainAndPredict(f, labels, classCount, inTrain, inTest, cand.config, options.seed,
                          options.threads, progress);
      int ok = 0;
      for (size_t i = 0; i < inTest.size(); ++i) {
        Eigen::Index best;
        prob.row(Eigen::Index(i)).maxCoeff(&best);
        ok += int(best) == labels[size_t(inTest[i])];
      }
      correct += ok;
      tested += int(inTest.size());
      cand.participantAccuracy.push_back(inTest.empty() ? NAN : double(ok) / double(inTest.size()));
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
  if (progress) progress->addTotal(config.trees);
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
  if (progress) progress->addTotal(int64_t(config.trees) * int64_t(study.participants.size()));
  for (int p = 0; p < int(study.participants.size()); ++p) {
    std::vector<int> train, test;
    for (size_t i = 0; i < study.trials.size(); ++i)
      (study.trials[i].participant == p ? test : train).push_back(int(i));
    if (test.empty() || train.empty()) continue;
    const Eigen::MatrixXf prob = trainAndPredict(f, labels, int(classes.size()), train, test,
                                                 config, seed, threads, progress);
    for (size_t i = 0; i < test.size(); ++i)
      all.row(test[i]) = prob.row(Eigen::Index(i));
    order.insert(order.end(), test.begin(), test.end());
  }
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
  if (progress) progress->addTotal(int64_t(config.trees) * folds);
  for (int k = 0; k < folds; ++k) {
    std::vector<int> train, test;
    for (size_t i = 0; i < study.trials.size(); ++i)
      (fold[i] == k ? test : train).push_back(int(i));
    if (test.empty() || train.empty()) continue;
    const Eigen::MatrixXf p = trainAndPredict(f, labels, int(classes.size()), train, test, config,
                                              seed, threads, progress);
    for (size_t i = 0; i < test.size(); ++i)
      prob.row(test[i]) = p.row(Eigen::Index(i));
  }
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
