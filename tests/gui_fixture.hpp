#pragma once
// A small, fixed study and a hand-built Analysis for the GUI tests. The analysis is assembled
// from deterministic synthetic out-of-fold probabilities with the evaluation's own functions, so
// the golden images depend on the views and the (spec-fixed) loss/fusion math, not on the
// forest's random numbers.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/decision.hpp"
#include "core/evaluation/fusion.hpp"
#include "core/evaluation/losses.hpp"
#include "core/live/recognizer.hpp"
#include "core/random.hpp"
#include "core/study.hpp"
#include "views/compare_view.hpp"
#include "views/live_view.hpp"

namespace ta::testing {

inline uint64_t mix(uint64_t x) {  // splitmix64 finaliser: a cheap deterministic hash
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline double unit(uint64_t seed) {
  return double(mix(seed) >> 11) * 0x1.0p-53;
}

inline Study fixtureStudy() {
  Study s;
  s.name = "fixture (3 participants)";
  s.description = "tests/gui_fixture.hpp";
  s.emotions = affectGridEmotions();
  s.emotionsOnAffectGrid = true;
  s.gestures = {"PAT", "STROKE", "HUG", "POKE"};
  s.participants = {"P01", "P02", "P03"};
  s.nominalSampleRate = 50;
  // 20 sensors on an oval body, x forward (head), y left; metres.
  for (int i = 0; i < 20; ++i) {
    const double a = 2 * M_PI * i / 14;
    PressureChannel ch;
    ch.name = "fsr" + std::to_string(i + 1);
    if (i < 14) {
      ch.region = i < 7 ? "left flank" : "right flank";
      ch.position = Eigen::Vector3f(float(0.16 * std::cos(a)), float(0.10 * std::sin(a)), 0.05f);
    } else {
      ch.region = "back";
      ch.position = Eigen::Vector3f(float(-0.10 + 0.04 * (i - 14)), 0.0f, 0.12f);
    }
    s.layout.pressure.push_back(ch);
  }
  s.layout.hasAccelerometer = true;
  int id = 0;
  for (int p = 0; p < 3; ++p)
    for (int e = 0; e < 9; ++e)
      for (int r = 0; r < 2; ++r) {
        Trial t;
        t.id = "p" + std::to_string(p + 1) + "_e" + std::to_string(e + 1) + "_" + std::to_string(r);
        t.participant = p;
        t.emotion = e;
        t.gesture = (e + r + p) % 4;
        t.sampleRate = 50;
        const int n = 100 + 20 * ((e + r) % 4);
        t.pressure = SignalMatrix::Zero(n, 20);
        t.accel = SignalMatrix::Zero(n, 3);
        const int centre = (3 * e + 5 * r + p) % 20;
        for (int k = 0; k < n; ++k) {
          const double env = std::sin(M_PI * k / (n - 1));
          const double tempo = 1.0 + 0.5 * (1 - s.emotions[e].arousal);
          for (int c = 0; c < 20; ++c) {
            const int d = std::min(std::abs(c - centre), 20 - std::abs(c - centre));
            const double w = std::exp(-0.5 * d * d);
            const double wave = 0.5 + 0.5 * std::sin(2 * M_PI * k / (50.0 / (tempo + t.gesture)));
            t.pressure(k, c) = float(std::round(900 * env * w * wave));
          }
          t.accel(k, 0) = float(0.3 * std::sin(0.2 * k * tempo));
          t.accel(k, 1) = float(0.2 * std::cos(0.13 * k));
          t.accel(k, 2) = float(1.0 + 0.1 * env * std::sin(0.5 * k));
        }
        s.trials.push_back(std::move(t));
        ++id;
      }
  // Survey: each gesture likely for some emotions (ratings 1..5).
  s.survey.resize(3, 9, s.gestures);
  for (int p = 0; p < 3; ++p)
    for (int e = 0; e < 9; ++e)
      for (int g = 0; g < 4; ++g)
        s.survey.rating(p, e, g) = uint8_t(1 + (e * 7 + g * 3 + p) % 5);
  return s;
}

// Out-of-fold-like probabilities: mass on the truth and its grid neighbours, plus noise.
inline Eigen::MatrixXf syntheticProbabilities(const std::vector<int>& truth, int classes,
                                              uint64_t seed, double strength) {
  Eigen::MatrixXf p(int(truth.size()), classes);
  for (int k = 0; k < int(truth.size()); ++k) {
    double sum = 0;
    for (int c = 0; c < classes; ++c) {
      const double v = unit(seed * 1000003 + k * 131 + c) +
                       (c == truth[k] ? strength * unit(seed + k) * 2 : 0) +
                       (std::abs(c - truth[k]) == 1 ? 0.4 : 0);
      p(k, c) = float(v);
      sum += v;
    }
    p.row(k) /= float(sum);
  }
  return p;
}

inline CvResult syntheticCv(const std::vector<int>& truth, const std::vector<int>& participant,
                            const std::vector<std::string>& classes, uint64_t seed, double strength,
                            bool individual) {
  CvResult cv;
  cv.classes = classes;
  cv.truth = truth;
  cv.participant = participant;
  const int c = int(classes.size());
  cv.probabilities = syntheticProbabilities(truth, c, seed, strength);
  cv.decided = decide(cv.probabilities, DecisionRule::Argmax);
  cv.fold.assign(truth.size(), 0);
  for (size_t k = 0; k < truth.size(); ++k)
    cv.fold[k] = int(k % 3);
  cv.confusion = confusionFromDecisions(truth, cv.decided, c);
  cv.pooledAccuracy = accuracyOf(truth, cv.decided);
  cv.accuracy = cv.pooledAccuracy;
  if (!individual) {
    cv.rowNormalised = rowNormalise(cv.confusion).p;
    return cv;
  }
  // The average of the participants' row-normalised matrices.
  const int participants = 1 + *std::max_element(participant.begin(), participant.end());
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(c, c);
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(c);
  double acc = 0;
  for (int p = 0; p < participants; ++p) {
    std::vector<int> t, d;
    for (size_t k = 0; k < truth.size(); ++k)
      if (participant[k] == p) t.push_back(truth[k]), d.push_back(cv.decided[k]);
    const RowDistribution rd = rowNormalise(confusionFromDecisions(t, d, c));
    for (int i = 0; i < c; ++i)
      if (rd.hasSamples[i]) sum.row(i) += rd.p.row(i), rows(i) += 1;
    acc += accuracyOf(t, d);
    cv.participantAccuracy.push_back(accuracyOf(t, d));
  }
  for (int i = 0; i < c; ++i)
    if (rows(i) > 0) sum.row(i) /= rows(i);
  cv.rowNormalised = sum;
  cv.accuracy = acc / participants;
  return cv;
}

// The Features view's inputs: the study's features, the metrics of the synthetic recognisers and
// a synthetic (deterministic) importance in which the first features matter most.
inline void addFixtureExplanation(Analysis& a, const Study& s) {
  FeatureOptions fo;
  fo.threads = 1;
  a.featureNames = featureNames(s, fo);
  a.trialFeatures = std::make_shared<const FeatureMatrix>(extractFeatures(s, fo));
  addMetrics(a.explanation, a, s.participants);
  const size_t p = a.featureNames.size();
  auto synthetic = [&](uint64_t seed) {
    FeatureImportance imp;
    imp.forests = 3;
    imp.trees = 50;
    for (size_t f = 0; f < p; ++f) {
      imp.permutation.push_back(0.08 * std::exp(-0.12 * double(f)) * (0.6 + 0.4 * unit(seed + f)));
      imp.permutationSpread.push_back(0.01 * unit(seed + 100 + f));
      imp.impurity.push_back(5 * unit(seed + 200 + f));
      imp.impuritySpread.push_back(0.5 * unit(seed + 300 + f));
    }
    imp.ranking.resize(p);
    for (size_t f = 0; f < p; ++f)
      imp.ranking[f] = int(f);
    std::stable_sort(imp.ranking.begin(), imp.ranking.end(), [&](int x, int y) {
      return imp.permutation[size_t(x)] > imp.permutation[size_t(y)];
    });
    return imp;
  };
  a.explanation.affectImportance = synthetic(1000);
  a.explanation.gestureImportance = synthetic(2000);
  a.explanation.participantImportance.trees = 50;
  for (size_t q = 0; q < s.participants.size(); ++q) {
    std::vector<double> v;
    for (size_t f = 0; f < p; ++f)
      v.push_back(0.05 * unit(3000 + 100 * q + f));
    a.explanation.participantImportance.permutation.push_back(v);
  }
}

// The Analysis the views draw, built as analyzeStudy would assemble it.
inline Analysis fixtureAnalysis(const Study& s) {
  Analysis a;
  a.options.forest.trees = 50;
  a.options.folds = 3;
  a.studyName = s.name;
  a.summary = summarize(s);
  a.emotions = s.emotions;
  for (const Emotion& e : s.emotions)
    a.emotionLabels.push_back(e.code);
  a.gestureLabels = s.gestures;
  a.subsetName = "all emotions";
  std::vector<int> truth, gestures, participants;
  for (int t = 0; t < int(s.trials.size()); ++t) {
    a.sampleTrial.push_back(t);
    truth.push_back(s.trials[t].emotion);
    gestures.push_back(s.trials[t].gesture);
    participants.push_back(s.trials[t].participant);
  }
  a.affectPooled = syntheticCv(truth, participants, a.emotionLabels, 11, 0.9, false);
  a.affectIndividual = syntheticCv(truth, participants, a.emotionLabels, 11, 1.4, true);
  a.gesturePooled = syntheticCv(gestures, participants, s.gestures, 23, 1.2, false);
  AffectGridResults g;
  g.losses = gridLosses(s.emotions);
  const RowDistribution pooled = rowNormalise(a.affectPooled->confusion);
  const Eigen::VectorXd counts = a.affectPooled->confusion.rowwise().sum();
  g.pooled = lossTables(g.losses, pooled, counts);
  g.nearMissPooled = nearMissAnalysis(g.pooled);
  g.gridPooled = confusionGrid(pooled, a.emotions, "pooled");
  g.gridPerfect = perfectConfusionGrid(a.emotions);
  const RowDistribution ind = rowNormalise(a.affectIndividual->rowNormalised);
  g.individual = lossTables(g.losses, ind, counts);
  g.nearMissIndividual = nearMissAnalysis(g.individual);
  g.gridIndividual = confusionGrid(ind, a.emotions, "individual");
  g.chosen = evaluateDecision(a.affectPooled->probabilities, truth, {}, g.losses);
  g.gridChosen = g.gridPooled;
  a.grid = std::move(g);
  a.priors = surveyPriors(s);
  a.fusion = buildFusionCache(a.affectPooled->probabilities, a.gesturePooled->probabilities, truth,
                              gestures, *a.priors);
  a.sweep = sweepAlpha(a.fusion, 0.1);
  SignificanceOptions significance;
  significance.bootstrap.resamples = 400;
  a.significance = computeSignificance(s, a, significance);
  // A null distribution without forests: 200 accuracies around chance.
  PermutationTest null;
  null.recogniser = "affect pooled";
  null.observed = a.affectPooled->accuracy;
  Rng rng(5);
  for (int k = 0; k < 200; ++k)
    null.null.push_back(1.0 / 9.0 + 0.02 * rng.normal());
  null.pValue = 1.0 / 201.0;
  null.nullMean = mean(null.null);
  a.significance.permutationTests.push_back(std::move(null));
  a.timings.total = 1.25;
  addFixtureExplanation(a, s);
  a.significance.perClass = analysisClassIntervals(a, significance.bootstrap);  // the table's
  return a;
}

// A live snapshot as a LiveSession would publish it mid-touch, without forests: synthetic
// probabilities (so the Live view's golden does not move with the forest), the fixture trial
// `trial`'s readings at 60% of it, three finished touches, fixed latency figures.
inline std::shared_ptr<const views::LiveSnapshot> fixtureLiveSnapshot(const Study& s, int trial) {
  auto model = std::make_shared<LiveModel>();
  model->layout = s.layout;
  model->emotions = s.emotions;
  model->emotionsOnAffectGrid = s.emotionsOnAffectGrid;
  model->gestures = s.gestures;
  model->sampleRate = s.nominalSampleRate;
  model->description = "fixture";
  auto snap = std::make_shared<views::LiveSnapshot>();
  snap->model = model;
  const Trial& t = s.trials[size_t(trial)];
  const Eigen::Index row = Eigen::Index(0.6 * double(t.pressure.rows()));
  for (Eigen::Index c = 0; c < t.pressure.cols(); ++c)
    snap->pressure.push_back(t.pressure(row, c));
  for (Eigen::Index c = 0; c < t.accel.cols(); ++c)
    snap->accel.push_back(t.accel(row, c));
  const int E = int(s.emotions.size()), G = int(s.gestures.size());
  // 150 updates over three touches; the current one converges on the trial's emotion.
  for (int u = 0; u < 150; ++u) {
    const int target = u < 50 ? 2 : u < 100 ? 5 : t.emotion;
    const Eigen::MatrixXf p =
        syntheticProbabilities({target}, E, 500 + u / 5, 0.3 + 0.02 * (u % 50));
    snap->emotionHistory.emplace_back(p.data(), p.data() + E);
  }
  LiveEstimate& e = snap->estimate;
  e.frames = 612;
  e.touching = true;
  e.touchNumber = 4;
  e.touchFrames = row + 1;
  e.touchSeconds = double(row + 1) / t.sampleRate;
  e.valid = true;
  e.emotionProbabilities = snap->emotionHistory.back();
  const Eigen::MatrixXf fused = syntheticProbabilities({t.emotion}, E, 77, 1.2);
  e.fusedProbabilities.assign(fused.data(), fused.data() + E);
  const Eigen::MatrixXf g = syntheticProbabilities({t.gesture}, G, 78, 1.0);
  e.gestureProbabilities.assign(g.data(), g.data() + G);
  e.emotion = int(std::max_element(e.fusedProbabilities.begin(), e.fusedProbabilities.end()) -
                  e.fusedProbabilities.begin());
  e.gesture = int(std::max_element(e.gestureProbabilities.begin(), e.gestureProbabilities.end()) -
                  e.gestureProbabilities.begin());
  e.activity = 3.2;
  // Three finished touches with the stream's true labels: right, a near miss, wrong.
  snap->addDecision({1, 2, 0, 0.41f, 2.4, FrameTruth{0, 2, 0}});
  snap->addDecision({2, 5, 1, 0.38f, 3.1, FrameTruth{3, 4, 1}});
  snap->addDecision({3, 5, 3, 0.29f, 2.2, FrameTruth{6, 0, 2}});
  snap->stream.frames = 612;
  snap->latencyP50 = 850;
  snap->latencyP99 = 4200;
  snap->source = "fixture";
  snap->status = "replay of 4 touches (fixture)";
  return snap;
}

inline std::shared_ptr<const EarlyRecognitionResult> fixtureEarly() {
  auto r = std::make_shared<EarlyRecognitionResult>();
  r->fractions = {0.1, 0.25, 0.5, 0.75, 1.0};
  r->emotionAccuracy = {0.21, 0.26, 0.29, 0.31, 0.32};
  r->gestureAccuracy = {0.17, 0.29, 0.37, 0.40, 0.43};
  r->meanSecondsSeen = {0.9, 2.2, 4.4, 6.6, 8.8};
  r->emotionChance = 1.0 / 9;
  r->gestureChance = 1.0 / 26;
  r->samples = 54;
  return r;
}

// A finished comparison of the five learners with fixed figures (the Compare view's golden does
// not move with the learners).
inline std::shared_ptr<const views::CompareSnapshot> fixtureComparison() {
  auto s = std::make_shared<views::CompareSnapshot>();
  s->study = "fixture";
  s->label = "emotions";
  s->protocol = "pooled 5-fold CV";
  s->samples = 54;
  s->seconds = 12.5;
  Comparison& c = s->comparison;
  c.participants = 3;
  c.lossKeys = {"LD", "LE", "LE2", "LC", "LV", "LA"};
  const double accuracy[] = {0.353, 0.352, 0.248, 0.240, 0.211};
  const char* names[] = {"forest (100 trees)", "xgboost (100 rounds, depth 3, eta 0.1)",
                         "svm (C 1, gamma 1 x scale)", "logistic (C 1)", "knn (k 5)"};
  for (size_t k = 0; k < allLearners().size(); ++k) {
    LearnerComparison l;
    l.kind = allLearners()[k];
    l.description = names[k];
    const double a = accuracy[k];
    l.accuracy = {a, a - 0.022, a + 0.020};
    l.macroF1 = {a - 0.03, a - 0.052, a - 0.011};
    for (int j = 0; j < 6; ++j) {
      const double v = 0.17 + 0.1 * j + (0.353 - a) * 0.8;
      l.expectedLoss.push_back({v, v - 0.02, v + 0.02});
    }
    l.meanDifference = a - accuracy[0];
    l.pValue = k == 0 ? 1 : k == 1 ? 0.425 : 0.0001;
    l.cv.seconds = 4.3 * double(k + 1);
    l.trainSeconds = 0.46 * double(k + 1);
    l.predictSeconds = 0.07 / double(k + 1);
    c.learners.push_back(l);
  }
  return s;
}

// The fixture study and its analysis, built once per test program and shared by its tests.
inline const std::shared_ptr<const Study>& sharedFixtureStudy() {
  static auto s = std::make_shared<const Study>(fixtureStudy());
  return s;
}
inline const std::shared_ptr<const Analysis>& sharedFixtureAnalysis() {
  static auto a = std::make_shared<const Analysis>(fixtureAnalysis(*sharedFixtureStudy()));
  return a;
}

}  // namespace ta::testing
