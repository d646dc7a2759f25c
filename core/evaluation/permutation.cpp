#include "core/evaluation/permutation.hpp"

#include <chrono>
#include <map>
#include <stdexcept>

#include "core/error.hpp"
#include "core/random.hpp"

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
  int atLeast = 0;
  double sum = 0;
  for (int k = 0; k < permutations; ++k) {
    if (progress && progress->cancelled()) throw Cancelled();
    const std::vector<int> labels =
        permuteWithinParticipants(observed.truth, observed.participant, seed, k);
    // Each permutation's trees are counted into `progress` when it is done: the caller sets the
    // total (crossValidate would add its own per call).
    Progress own;
    const CvResult r = crossValidate(x, labels, observed.classes, observed.participant, cv,
                                     progress ? &own : nullptr);
    if (progress) progress->advance(own.done.load());
    test.null.push_back(r.accuracy);
    sum += r.accuracy;
    atLeast += r.accuracy >= observed.accuracy;
  }
  if (permutations > 0) {
    test.pValue = double(1 + atLeast) / double(1 + permutations);
    test.nullMean = sum / permutations;
  }
  test.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return test;
}

}  // namespace ta
