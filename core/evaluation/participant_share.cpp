#include "core/evaluation/participant_share.hpp"

#include <stdexcept>

namespace ta {
namespace {

void restrict(std::optional<CvResult>& r, int participant) {
  if (r) r = restrictToParticipant(*r, participant);
}

// The fusion cache's rows of the participant's samples (`rows`: indices of the pooled samples).
FusionCache restrictFusion(const FusionCache& cache, const std::vector<Eigen::Index>& rows) {
  FusionCache out;
  auto take = [&](const Eigen::MatrixXf& m) {
    Eigen::MatrixXf t(Eigen::Index(rows.size()), m.cols());
    for (size_t k = 0; k < rows.size(); ++k)
      t.row(Eigen::Index(k)) = m.row(rows[k]);
    return t;
  };
  for (Eigen::Index i : rows) {
    out.truth.push_back(cache.truth[size_t(i)]);
    out.gestureTruth.push_back(cache.gestureTruth[size_t(i)]);
  }
  out.affect = take(cache.affect);
  out.fromRecogniser = take(cache.fromRecogniser);
  out.fromOracle = take(cache.fromOracle);
  return out;
}

// The samples of `participant`, from whichever recogniser the analysis has.
std::vector<Eigen::Index> samplesOf(const Analysis& a, int participant) {
  if (a.affectPooled) return samplesOfParticipant(*a.affectPooled, participant);
  if (a.gesturePooled) return samplesOfParticipant(*a.gesturePooled, participant);
  return {};
}

}  // namespace

Analysis participantShare(const Analysis& a, int participant, const std::string& participantId) {
  const std::vector<Eigen::Index> rows = samplesOf(a, participant);
  if (rows.empty())
    throw std::out_of_range("participant " + participantId + " has no samples in the analysis");
  Analysis s = a;
  s.studyName = a.studyName + ", " + participantId;
  s.sampleTrial.clear();
  for (Eigen::Index i : rows)
    s.sampleTrial.push_back(a.sampleTrial[size_t(i)]);
  restrict(s.affectPooled, participant);
  restrict(s.affectIndividual, participant);
  restrict(s.gesturePooled, participant);
  restrict(s.affectLopo, participant);
  if (s.gesturePooled)
    s.topGestureConfusions = topConfusions(*s.gesturePooled, a.options.topGestureConfusions);
  if (a.grid) s.grid = affectGridResults(s, a.grid->losses);
  if (!a.fusion.empty()) {
    s.fusion = restrictFusion(a.fusion, rows);
    s.sweep = sweepAlpha(s.fusion, a.options.alphaStep);
  }
  return s;
}

}  // namespace ta
