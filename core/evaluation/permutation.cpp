#include "core/evaluation/permutation.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta {

std::vector<int> permuteWithinParticipants(const std::vector<int>& labels,
                                           const std::vector<int>& participants, uint64_t seed,
                                           int permutation) {
  if (labels.size() != participants.size())
    throw std::invalid_argument("permuteWithinParticipants: labels and participants differ");
  std::map<int, std::vector<size_t>> rowsOf;
  for (size_t i = 0; i < labels.size(); ++i)
    rowsOf[participants[i]].push_back(i);
  std::vector<int> out(labels.size());
  Rng rng(deriveSeed(seed, uint64_t(permutation)));
  for (const auto& [participant, rows] : rowsOf) {
    std::vector<int> own;
    own.reserve(rows.size());
    for (size_t r : rows)
      own.push_back(labels[r]);
    rng.shuffle(own.begin(), own.end());
    for (size_t j = 0; j < rows.size(); ++j)
      out[rows[j]] = own[j];
  }
  return out;
}

PermutationTest permutationTest(const FeatureMatrix& x, const CvResult& observed,
                                const CvOptions& options, int permutations, uint64_t seed,
                                Progress* progress) {
  if (permutations < 0) throw std::invalid_argument("permutationTest: permutations < 0");
  const auto started = std::chrono::steady_clock::now();
  PermutationTest test;
  test.observed = observed.accuracy;
  CvOptions cv = options;
  if (cv.mode == CvMode::Pooled || cv.mode == CvMode::Individual) cv.foldOverride = observed.fold;
  // Permutations run side by side, each cross-validation on one thread: no thread waits for
  // another inside a CV (for its last forest), and each permutation writes its own slot, so the
  // null is the same for any thread count (a CV's result does not depend on its threads).
  const int lanes = std::min(ThreadPool::resolveThreads(options.forest.threads), permutations);
  if (lanes > 1) cv.forest.threads = 1;
  test.null.assign(size_t(permutations), 0.0);
  ThreadPool pool(std::max(1, lanes));
  pool.parallelFor(permutations, [&](int64_t k, int) {
    if (progress && progress->cancelled()) throw Cancelled();
    const std::vector<int> labels =
        permuteWithinParticipants(observed.truth, observed.participant, seed, int(k));
    // Each permutation's trees are counted into `progress` when it is done: the caller sets the
    // total (crossValidate would add its own per call).
    Progress own;
    const CvResult r = crossValidate(x, labels, observed.classes, observed.participant, cv,
                                     progress ? &own : nullptr);
    if (progress) progress->advance(own.done.load());
    test.null[size_t(k)] = r.accuracy;
  });
  int atLeast = 0;
  double sum = 0;
  for (double accuracy : test.null) {  // in permutation order, whatever ran first
    sum += accuracy;
    atLeast += accuracy >= observed.accuracy;
  }
  if (permutations > 0) {
    test.pValue = double(1 + atLeast) / double(1 + permutations);
    test.nullMean = sum / permutations;
  }
  test.seconds = secondsSince(started);
  return test;
}

}  // namespace ta
