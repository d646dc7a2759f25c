#pragma once
// The batched searches of tiny nodes (the AVX-512 kernels score several candidate columns in one
// call) and of a presorted tree's nodes. A batch draws its candidates up front; where a perfect
// split ends the search inside it, the later draws are taken back, so the random stream, and the
// tree, are those of the one-at-a-time search.
#include <algorithm>
#include <bit>

#include "core/forest/grow/tree_grower.hpp"

namespace ta::detail {
namespace {

// One step of a resolve loop, which takes a kernel's boundary lanes in the one-at-a-time
// search's order: whether lane i beats the best so far (as beatsScore), which it then becomes.
// Without a branch: records are unpredictable, so the loops keep the last one in a conditional
// move and act on it once, after the loop. The quotient is taken before the comparison, off the
// chain from one lane to the next.
template <typename Scores>
bool raiseBest(const Scores& scores, int i, double& best) {
  const double num = scores.num[i], den = scores.den[i];
  const double quotient = num / den;
  const bool beats = num > best * den;
  uint64_t bestBits = std::bit_cast<uint64_t>(best);
  const uint64_t quotientBits = std::bit_cast<uint64_t>(quotient);
  bestBits = beats ? quotientBits : bestBits;  // integers: a cmov, where a double may branch
  best = std::bit_cast<double>(bestBits);
  return beats;
}

}  // namespace

// Candidates k..k+batch-1 were drawn from `before` on; the search ended at k+b: the later
// draws are undone, so the random stream and featurePerm are the one-at-a-time search's.
inline void TreeGrower::takeBackDrawsAfter(int b, int k, int batch, const int* swappedWith,
                                           const Rng& before, Rng& rng) {
  int* perm = ws_.featurePerm.data();
  for (int later = batch - 1; later > b; --later)
    std::swap(perm[k + later], perm[swappedWith[later]]);
  rng = before;
  for (int drawn = 0; drawn <= b; ++drawn)
    rng.below(uint32_t(ctx_.data->features - (k + drawn)));
}

// Nodes of up to 8 rows (scoreSegmentedTinyNodeAvx512): one register holds 4 candidates (up to
// 4 rows) or 2 (up to 8), so the first call scores that many at the cost of one, and the next
// call all the others (up to 4 registers). But a node of 5 to 8 rows, and a pooled tree's of up
// to 4, scores all its candidates in one call (mtry 7: four registers of two, two of four):
// with 9 classes most nodes of 8 rows and half of 4 need a second call, which costs more than
// the registers (measured, emotions: 8 rows -2.1% pooled and per participant; 4 rows -2.1%
// pooled, +1.2% per participant, whose kernels differ).
inline Split TreeGrower::segmentedTinySplit(Rng& rng, const uint32_t* idx,
                                            const uint32_t* classDraws, uint32_t m,
                                            const LocalRows& localRows, const NodeClasses& node) {
  const BinnedData& d = *ctx_.data;
  const int mtry = std::min(ctx_.mtry, d.features);
  const int eightLanes = m > 4;  // segments of 8 lanes, else 4
  const int segmentBits = eightLanes ? 3 : 2, perRegister = 16 >> segmentBits;
  const int firstRegisters = eightLanes ? 4 : presorted_ ? 1 : 2;
  Split best;
  TinySegmentScores scores;
  for (int k = 0; k < mtry;) {
    const int registers = std::min(k == 0 ? firstRegisters : kMostSegmentRegisters,
                                   (mtry - k + perRegister - 1) / perRegister);
    const int batch = std::min(registers * perRegister, mtry - k);
    const Rng before = rng;
    int feature[16], swappedWith[16];
    int32_t offset[16];
    const uint8_t* order[16];
    const uint8_t* codes[16];
    for (int b = 0; b < batch; ++b) {
      feature[b] = drawCandidate(k + b, rng, &swappedWith[b]);
      if (presorted_) {
        const size_t at = size_t(feature[b]) * kPresortedStride;
        order[b] = ws_.presorted.order.data() + at;
        codes[b] = ws_.presorted.codes.data() + at;
      } else {
        offset[b] = int32_t(int64_t(feature[b]) * d.rows);
      }
    }
    if (presorted_) {
      kernels_->presortedSegments(wide_, eightLanes ? 8 : 4, registers)(
          order, codes, batch, localRows, ws_.presorted, int(m), node, best.score, &scores);
    } else {
      for (int b = batch; b < registers * perRegister; ++b)
        offset[b] = offset[0];  // unused slots: any column
      kernels_->segmentedNode(eightLanes ? 8 : 4, registers)(
          d.codes.data(), offset, batch, idx, classDraws, int(m), node, best.score, &scores);
    }
    int record = -1;
    for (uint64_t lanes = scores.beatsFloor; lanes != 0; lanes &= lanes - 1) {
      const int i = __builtin_ctzll(lanes);
      record = raiseBest(scores, i, best.score) ? i : record;
    }
    if (record >= 0) {
      const int b = record >> segmentBits;
      best.feature = feature[b];
      best.bin = scores.code[record];
      if (best.score >= double(node.total)) {  // see tinyNodeSplit
        takeBackDrawsAfter(b, k, batch, swappedWith, before, rng);
        return best;
      }
    }
    k += batch;
  }
  return best;
}

// Tiny nodes (scoreTinyNodeAvx512). A perfect split ends the search, but with 9 classes a node
// of more than 8 rows rarely has one (3% of those of 9-16 rows), so a node of up to 16 rows
// scores up to kTinyNodeMostCandidates candidates, all of mtry 7, in its first call (20 ns a
// candidate at 6, 45 alone; measured: -1% pooled, -2.7% per participant). Larger nodes take a first
// call of one or two candidates, then the others kTinyNodeMostCandidates - 1 (17-32 rows) or
// kLargeTinyNodeMostCandidates at a time. If a perfect split ends the search inside a batch, the
// draws after it are taken back, so the random stream is exactly that of the one-at-a-time search.
inline Split TreeGrower::tinyNodeSplit(Rng& rng, const uint32_t* idx, const uint32_t* classDraws,
                                       uint32_t m, const LocalRows& localRows,
                                       const NodeClasses& node) {
  const BinnedData& d = *ctx_.data;
  const int mtry = std::min(ctx_.mtry, d.features);
  Split best;
  TinyNodeScores scores[kTinyNodeMostCandidates];
  // Registers of 16 rows a candidate (33-48 rows: three; measured -1.2% pooled against four).
  const int registers = m > 48 ? 4 : m > 32 ? 3 : m > 16 ? 2 : 1;
  const int largestBatch = registers == 1   ? kTinyNodeMostCandidates
                           : registers == 2 ? kTinyNodeMostCandidates - 1
                                            : kLargeTinyNodeMostCandidates;
  // Two in the first call of 17-48 rows, where a second candidate costs little more than the
  // first (measured: -1% per participant, -0.4% pooled); one of 49-64.
  const int firstBatch = registers == 1 ? largestBatch : registers == 4 ? 1 : 2;
  for (int k = 0; k < mtry;) {
    const int batch = std::min(k == 0 ? firstBatch : largestBatch, mtry - k);
    const Rng before = rng;
    int feature[kTinyNodeMostCandidates], swappedWith[kTinyNodeMostCandidates];
    const uint8_t* cols[kTinyNodeMostCandidates];  // or the presorted order
    const uint8_t* presortedCodes[kTinyNodeMostCandidates];
    for (int b = 0; b < batch; ++b) {
      feature[b] = drawCandidate(k + b, rng, &swappedWith[b]);
      // A constant column has no boundary: nothing beats.
      if (presorted_) {
        const size_t at = size_t(feature[b]) * kPresortedStride;
        cols[b] = ws_.presorted.order.data() + at;
        presortedCodes[b] = ws_.presorted.codes.data() + at;
      } else {
        cols[b] = d.column(feature[b]);
      }
    }
    if (presorted_)
      kernels_->presortedTinyNode(wide_, registers, batch)(
          cols, presortedCodes, localRows, ws_.presorted, int(m), node, best.score, scores);
    else
      kernels_->tinyNode(registers, batch)(cols, idx, classDraws, int(m), node, best.score, scores);
    // The boundaries that beat the floor, in the one-at-a-time search's order (candidate by
    // candidate, codes ascending), packed into words of `perWord` candidates: one loop over all
    // of them rather than one per candidate (each loop's exit is a mispredicted branch).
    const int lanesPerCandidate = 16 * registers, perWord = 64 / lanesPerCandidate;
    const int candidateShift = __builtin_ctz(uint32_t(lanesPerCandidate));  // if perWord > 1
    int recordCandidate = -1, recordLane = 0;
    for (int first = 0; first < batch; first += perWord) {
      uint64_t lanes = 0;
      for (int b = first; b < std::min(batch, first + perWord); ++b)
        lanes |= scores[b].beatsFloor << ((b - first) * lanesPerCandidate);
      for (; lanes != 0; lanes &= lanes - 1) {
        const int bit = __builtin_ctzll(lanes);
        const int b = perWord == 1 ? first : first + (bit >> candidateShift);
        const int i = perWord == 1 ? bit : bit & (lanesPerCandidate - 1);
        const bool record = raiseBest(scores[b], i, best.score);
        recordCandidate = record ? b : recordCandidate;
        recordLane = record ? i : recordLane;
      }
    }
    if (recordCandidate >= 0) {
      const int b = recordCandidate;
      best.feature = feature[b];
      best.bin = scores[b].code[recordLane];
      // Both children pure: nothing later can beat it (its score is the node's total, and
      // improves() is strict), so the search ends at candidate b, the first to reach it.
      if (best.score >= double(node.total)) {
        takeBackDrawsAfter(b, k, batch, swappedWith, before, rng);
        return best;
      }
    }
    k += batch;
  }
  return best;
}

// A presorted tree's node of 65 to 127 rows (scorePresortedWideNodeAvx512): one candidate a
// call, by the smallest kernel that fits the node.
inline Split TreeGrower::wideNodeSplit(Rng& rng, uint32_t m, const LocalRows& localRows,
                                       const NodeClasses& node) {
  const int mtry = std::min(ctx_.mtry, ctx_.data->features);
  Split best;
  WideNodeScores scores;
  const PresortedWideNodeFn kernel = kernels_->presortedWideNode(m);
  for (int k = 0; k < mtry; ++k) {
    const int feature = drawCandidate(k, rng);
    const size_t at = size_t(feature) * kPresortedStride;
    kernel(ws_.presorted.order.data() + at, ws_.presorted.codes.data() + at, localRows,
           ws_.presorted, int(m), node, best.score, &scores);
    int record = -1;
    for (int w = 0; w < 2; ++w)
      for (uint64_t lanes = uint64_t(scores.beatsFloor >> (64 * w)); lanes != 0;
           lanes &= lanes - 1) {
        const int i = 64 * w + __builtin_ctzll(lanes);
        record = raiseBest(scores, i, best.score) ? i : record;
      }
    if (record >= 0) {
      best.feature = feature;
      best.bin = scores.code[record];
      if (best.score >= double(node.total)) return best;  // see tinyNodeSplit
    }
  }
  return best;
}

// A presorted tree's node of two rows, of two classes (else it is a leaf): the first candidate
// whose codes of them differ splits it into two pure children, which ends the search, as in
// segmentedTinySplit (between the codes, the lower goes left).
inline Split TreeGrower::twoRowSplit(Rng& rng, const LocalRows& rows, int64_t total) {
  const BinnedData& d = *ctx_.data;
  const int first = firstLocalRow(rows);
  LocalRows others = rows;
  others.word[first / 64] &= others.word[first / 64] - 1;
  const uint32_t rowA = ws_.presorted.row[first], rowB = ws_.presorted.row[firstLocalRow(others)];
  const int mtry = std::min(ctx_.mtry, d.features);
  for (int k = 0; k < mtry; ++k) {
    const int feature = drawCandidate(k, rng);
    const uint8_t* column = d.column(feature);
    if (column[rowA] != column[rowB])
      return {double(total), feature, std::min(column[rowA], column[rowB])};
  }
  return {};
}

}  // namespace ta::detail
