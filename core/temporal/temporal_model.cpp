#include "core/temporal/temporal_model.hpp"

#include <stdexcept>

#include "core/learners/logistic.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

std::vector<const ChannelSeries*> pick(const std::vector<ChannelSeries>& all,
                                       const std::vector<int>& trials) {
  std::vector<const ChannelSeries*> out;
  for (int t : trials)
    out.push_back(&all.at(size_t(t)));
  return out;
}

}  // namespace

std::vector<ChannelSeries> studyChannels(const Study& study, int threads) {
  std::vector<ChannelSeries> out(study.trials.size());
  ThreadPool pool(ThreadPool::resolveThreads(threads));
  pool.parallelFor(int64_t(study.trials.size()), [&](int64_t i, int) {
    out[size_t(i)] = frameChannels(study.trials[size_t(i)], study.layout);
  });
  return out;
}

void TemporalModel::fit(const std::vector<const ChannelSeries*>& series,
                        const std::vector<int>& labels, int classCount, uint64_t seed,
                        int threads) {
  if (series.size() != labels.size() || series.empty())
    throw std::invalid_argument("temporal model: series and labels differ or are empty");
  transform_.fit(series, options_, seed);
  HyperParameters h;
  h.cost = options_.cost;
  classifier_ = makeLogistic(h);
  classifier_->fit(transform_.apply(series, threads), labels, classCount);
}

Eigen::MatrixXf TemporalModel::predictProbabilities(const std::vector<const ChannelSeries*>& series,
                                                    int threads) const {
  if (!classifier_) throw std::logic_error("temporal model: predict before fit");
  if (series.empty()) return Eigen::MatrixXf(0, classifier_->classCount());
  return classifier_->predictProbabilities(transform_.apply(series, threads));
}

Eigen::MatrixXf temporalTrainAndPredict(const std::vector<ChannelSeries>& series,
                                        const std::vector<int>& labels, int classCount,
                                        const std::vector<int>& trainTrials,
                                        const std::vector<int>& testTrials,
                                        const RocketOptions& options, uint64_t seed, int threads) {
  if (trainTrials.empty()) throw std::invalid_argument("temporal model: no training trials");
  std::vector<int> trainLabels;
  for (int t : trainTrials)
    trainLabels.push_back(labels.at(size_t(t)));
  TemporalModel model(options);
  model.fit(pick(series, trainTrials), trainLabels, classCount, seed, threads);
  Eigen::MatrixXf out = model.predictProbabilities(pick(series, testTrials), threads);
  if (testTrials.empty()) out.resize(0, classCount);
  return out;
}

}  // namespace ta
