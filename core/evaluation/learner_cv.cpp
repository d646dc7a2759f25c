#include "core/evaluation/learner_cv.hpp"

#include "core/error.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta::detail {
namespace {

FeatureMatrix rowsOf(const FeatureMatrix& x, const std::vector<int>& rows) {
  FeatureMatrix out(Eigen::Index(rows.size()), x.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    out.row(Eigen::Index(i)) = x.row(rows[i]);
  return out;
}

std::vector<int> pick(const std::vector<int>& values, const std::vector<int>& rows) {
  std::vector<int> out;
  out.reserve(rows.size());
  for (int r : rows)
    out.push_back(values[size_t(r)]);
  return out;
}

}  // namespace

void fitSplitLearners(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                      const std::vector<int>& participants, const std::vector<LearnerSplit>& splits,
                      const CvOptions& options, Progress* progress, CvResult& result) {
  const int64_t steps = std::max(1, options.forest.trees);
  if (progress) progress->addTotal(int64_t(splits.size()) * steps);
  result.chosenParameters.assign(splits.size(), "");
  ThreadPool pool(ThreadPool::resolveThreads(options.forest.threads));
  pool.parallelFor(int64_t(splits.size()), [&](int64_t si, int) {
    if (progress && progress->cancelled()) throw Cancelled();
    const LearnerSplit& s = splits[size_t(si)];
    const FittedLearner fitted = fitLearner(
        rowsOf(x, *s.train), pick(labels, *s.train), classCount, pick(participants, *s.train),
        options.learner, options.forest, deriveSeed(options.forest.seed, uint64_t(si)), 1);
    const Eigen::MatrixXf p = fitted.model->predictProbabilities(rowsOf(x, *s.test));
    for (size_t i = 0; i < s.test->size(); ++i) {
      const int row = (*s.test)[i];
      int best = 0;
      for (int k = 0; k < classCount; ++k) {
        result.probabilities(row, k) = p(Eigen::Index(i), k);
        if (p(Eigen::Index(i), k) > p(Eigen::Index(i), best)) best = k;
      }
      result.decided[size_t(row)] = best;
      result.fold[size_t(row)] = s.fold;
    }
    result.chosenParameters[size_t(si)] = fitted.chosen.describe(options.learner.kind);
    if (progress) progress->advance(steps);
  });
}

}  // namespace ta::detail
