#pragma once
// The temporal model of the HAART pipeline (docs/haart.md#temporal-model): MiniRocket-style
// kernels over every trial's per-frame channels (core/temporal/minirocket.hpp), then the
// multinomial logistic regression of core/learners/logistic on the transform, standardised on the
// training trials. One row per whole trial: the kernels see the full sequence of frames.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/learners/learner.hpp"
#include "core/study.hpp"
#include "core/temporal/frame_channels.hpp"
#include "core/temporal/minirocket.hpp"

namespace ta {

// frameChannels of every trial of the study, in trial order.
std::vector<ChannelSeries> studyChannels(const Study& study, int threads);

class TemporalModel {
 public:
  explicit TemporalModel(RocketOptions options = {}) : options_(options) {}
  // Fits the transform and the logistic regression on these series only.
  void fit(const std::vector<const ChannelSeries*>& series, const std::vector<int>& labels,
           int classCount, uint64_t seed, int threads);
  Eigen::MatrixXf predictProbabilities(const std::vector<const ChannelSeries*>& series,
                                       int threads) const;
  const RocketTransform& transform() const { return transform_; }

 private:
  RocketOptions options_;
  RocketTransform transform_;
  std::unique_ptr<Learner> classifier_;
};

// Trains on trainTrials and returns one row of class probabilities per test trial. Reads the
// series of trainTrials for every fitted part and those of testTrials only to predict them.
Eigen::MatrixXf temporalTrainAndPredict(const std::vector<ChannelSeries>& series,
                                        const std::vector<int>& labels, int classCount,
                                        const std::vector<int>& trainTrials,
                                        const std::vector<int>& testTrials,
                                        const RocketOptions& options, uint64_t seed, int threads);

}  // namespace ta
