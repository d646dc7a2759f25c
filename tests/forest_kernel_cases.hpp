#pragma once
// What the forest's kernel tests share: random nodes, the brute-force and sorted-key searches they
// are checked against, and the kernels of every instruction-set level up to the one in use
// (core/forest/kernels/table.hpp; TOUCHAFFECT_ISA caps it).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "core/forest/binning.hpp"
#include "core/forest/forest.hpp"
#include "core/forest/kernels/portable.hpp"
#include "core/forest/kernels/table.hpp"
#include "core/isa.hpp"
#include "core/random.hpp"

namespace {

using ta::Isa;
using ta::detail::Boundary;
using ta::detail::NodeClasses;

inline bool atLeast(Isa level) {
  return ta::isaLevel() >= level;
}
const ta::detail::KernelTable& tableAt(Isa level) {
  return ta::detail::kernelTableAt(level);
}
// Registers of 16 rows a candidate of a tiny node of m rows.
inline int tinyNodeRegisters(int m) {
  return (m + 15) / 16;
}

struct Row {
  int code, cls, draws;
};

// A random node: m rows over `codes` codes (few codes = many rows per code), classes, draws 1..4.
inline std::vector<Row> randomNode(ta::Rng& rng, int m, int codes, int classes) {
  std::vector<Row> rows(static_cast<size_t>(m));
  const int offset = int(rng.below(uint32_t(256 - codes + 1)));
  for (Row& r : rows)
    r = {offset + int(rng.below(uint32_t(codes))), int(rng.below(uint32_t(classes))),
         1 + int(rng.below(4))};
  return rows;
}

// By definition: every boundary between distinct codes, score sum_l^2/n_l + sum_r^2/n_r, the
// first maximum.
inline Boundary bruteForce(const std::vector<Row>& rows, int classes) {
  Boundary best{-1, -1};
  for (int cut = 0; cut < 255; ++cut) {
    std::vector<double> left(size_t(classes), 0), right(size_t(classes), 0);
    double nLeft = 0, nRight = 0;
    for (const Row& r : rows) {
      (r.code <= cut ? left : right)[size_t(r.cls)] += r.draws;
      (r.code <= cut ? nLeft : nRight) += r.draws;
    }
    if (nLeft == 0 || nRight == 0) continue;
    double sl = 0, sr = 0;
    for (int k = 0; k < classes; ++k) {
      sl += left[size_t(k)] * left[size_t(k)];
      sr += right[size_t(k)] * right[size_t(k)];
    }
    const double score = sl / nLeft + sr / nRight;
    if (score > best.score * (1 + 1e-12)) best = {score, cut};
  }
  return best;
}

struct Node {
  std::vector<int32_t> count;
  NodeClasses classes;
};

inline Node nodeOf(const std::vector<Row>& rows, int lanes) {
  Node n;
  n.count.assign(size_t(lanes), 0);
  int64_t total = 0, sumSq = 0;
  for (const Row& r : rows) {
    n.count[size_t(r.cls)] += r.draws;
    total += r.draws;
  }
  for (int32_t c : n.count)
    sumSq += int64_t(c) * c;
  n.classes = {n.count.data(), total, sumSq};
  return n;
}

template <int L>
Boundary runHistogram(const std::vector<Row>& rows, const ta::detail::HistogramSweep& kernel,
                      double floor = -1.0) {
  std::vector<int16_t> hist(ta::detail::kHistogramRows * L, 0);
  std::vector<int32_t> binDraws(ta::detail::kHistogramRows, 0);
  uint64_t occupied[4] = {0, 0, 0, 0};
  for (const Row& r : rows) {
    hist[size_t(r.code * L + r.cls)] += int16_t(r.draws);
    binDraws[size_t(r.code)] += r.draws;
    occupied[r.code >> 6] |= uint64_t(1) << (r.code & 63);
  }
  const Node node = nodeOf(rows, L);
  // Both ways of listing the occupied codes give the same list.
  uint16_t codes[ta::detail::kOccupiedListSize], codesOfDraws[ta::detail::kOccupiedListSize];
  const int n = ta::detail::listOccupied(occupied, codes);
  EXPECT_EQ(ta::detail::listOccupied(binDraws.data(), 256, codesOfDraws), n);
  EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
  EXPECT_EQ(ta::detail::kernelTable().listOccupiedOfDraws(binDraws.data(), 256, codesOfDraws), n);
  EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
  if (atLeast(Isa::Avx2)) {
    std::vector<uint8_t> seen(256 + 32, 0);
    for (const Row& r : rows)
      seen[size_t(r.code)] = 0xFF;
    EXPECT_EQ(tableAt(Isa::Avx2).listOccupiedOfSeen(seen.data(), 256, codesOfDraws), n);
    EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](uint8_t v) { return v == 0; }));
    if (atLeast(Isa::Avx512Vbmi2)) {
      // Every count of bins from the largest code on: a last step of 1 to 64 codes.
      const int bins =
          1 + std::max_element(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
                return a.code < b.code;
              })->code;
      for (int b = bins; b <= 256; b += 1 + b % 7) {
        for (const Row& r : rows)
          seen[size_t(r.code)] = 0xFF;
        std::fill(codesOfDraws, codesOfDraws + ta::detail::kOccupiedListSize, uint16_t(0xABCD));
        EXPECT_EQ(tableAt(Isa::Avx512Vbmi2).listOccupiedOfSeen(seen.data(), b, codesOfDraws), n)
            << b;
        EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
        EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](uint8_t v) { return v == 0; }));
      }
    }
  }
  // A sweep that takes the left draws from the histogram's lanes (AVX-512): its caller leaves
  // binDraws zero.
  if (!kernel.takesDraws) std::fill(binDraws.begin(), binDraws.end(), 0);
  const Boundary b = kernel.sweep(hist.data(), binDraws.data(), codes, n, node.classes, floor);
  for (int16_t h : hist)
    EXPECT_EQ(h, 0) << "the histogram must be all zero again";
  for (int32_t w : binDraws)
    EXPECT_EQ(w, 0);
  return b;
}

// The ranked-sweep kernel: rows as (code << 8 | row) keys and per-row class vectors.
template <int L>
inline Boundary runRanked(const std::vector<Row>& rows) {
  const int m = int(rows.size());
  std::vector<uint16_t> keys(ta::detail::kRankedSweepMaxRows,
                             0xABCD);  // slots past m must be ignored
  std::vector<int16_t> rowClasses(size_t((ta::detail::kRankedSweepMaxRows + 1) * L), 0);
  std::vector<int32_t> draws(ta::detail::kRankedSweepMaxRows + 1, 0);
  for (int q = 0; q < m; ++q) {
    keys[size_t(q)] = uint16_t(rows[size_t(q)].code << 8 | q);
    rowClasses[size_t(q * L + rows[size_t(q)].cls)] = int16_t(rows[size_t(q)].draws);
    draws[size_t(q)] = rows[size_t(q)].draws;
  }
  const Node node = nodeOf(rows, L);
  return tableAt(Isa::Avx2).forLanes(L)->rankedSweep(keys.data(), m, rowClasses.data(),
                                                     draws.data(), node.classes, -1.0);
}

// The tiny-node kernel reads each row's code from a column by row number: row q is row q here.
struct TinyColumns {
  std::vector<std::vector<uint8_t>> columns;  // each padded as BinnedData pads its codes
  std::vector<uint32_t> idx, classDraws;
  std::vector<const uint8_t*> pointers;
};

inline TinyColumns tinyColumns(const std::vector<std::vector<Row>>& candidates) {
  TinyColumns t;
  for (const std::vector<Row>& rows : candidates) {
    std::vector<uint8_t> col(rows.size() + ta::detail::kCodePadding, 0);
    for (size_t q = 0; q < rows.size(); ++q)
      col[q] = uint8_t(rows[q].code);
    t.columns.push_back(std::move(col));
  }
  for (size_t q = 0; q < candidates[0].size(); ++q) {
    t.idx.push_back(uint32_t(q));
    t.classDraws.push_back(uint32_t(candidates[0][q].cls) << ta::detail::kKeyClassShift |
                           uint32_t(candidates[0][q].draws));
  }
  for (const auto& col : t.columns)
    t.pointers.push_back(col.data());
  return t;
}

template <int L>
inline Boundary runTiny(const std::vector<Row>& rows) {
  const TinyColumns t = tinyColumns({rows});
  const Node node = nodeOf(rows, L);
  const int m = int(rows.size());
  ta::detail::TinyNodeScores scores;
  tableAt(Isa::Avx512)
      .forLanes(L)
      ->tinyNode(tinyNodeRegisters(m), 1)(t.pointers.data(), t.idx.data(), t.classDraws.data(), m,
                                          node.classes, -1.0, &scores);
  return ta::detail::bestTinyNodeBoundary(scores, node.classes, -1.0);
}

inline Boundary runSorted(std::vector<Row> rows, int classes, double floor = -1.0) {
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.code < b.code; });
  std::vector<uint32_t> keys;
  for (const Row& r : rows)
    keys.push_back(uint32_t(r.code) << ta::detail::kKeyCodeShift |
                   uint32_t(r.cls) << ta::detail::kKeyClassShift | uint32_t(r.draws));
  const Node node = nodeOf(rows, classes);
  std::vector<int64_t> left(size_t(classes), 0);
  return ta::detail::sweepSortedKeys(keys.data(), uint32_t(keys.size()), node.classes, left.data(),
                                     floor);
}

inline void expectSame(const Boundary& got, const Boundary& want, const char* kernel, int trial) {
  EXPECT_EQ(got.bin, want.bin) << kernel << " trial " << trial;
  if (want.bin >= 0) {
    EXPECT_NEAR(got.score, want.score, 1e-9 * want.score) << kernel;
  }
}

// A call's result as the forest takes it: the last record of its boundary lanes in order
// (candidate by candidate, codes ascending), from the best before the call.
struct Record {
  int candidate = -1, bin = -1;
  double score;
};
// The one-at-a-time search over the call's candidate columns.
inline Record sequentialSearch(const std::vector<std::vector<Row>>& columns, int classes,
                               double start) {
  Record r{-1, -1, start};
  for (size_t b = 0; b < columns.size(); ++b) {
    const Boundary found = runSorted(columns[b], classes, r.score);
    if (found.bin >= 0) r = {int(b), found.bin, found.score};
  }
  return r;
}
// Takes candidate b's lanes first..first+count-1 of a kernel's scores, as the forest's loops do.
template <typename Scores>
void takeLanes(const Scores& s, int first, int count, int b, Record& r) {
  for (int i = first; i < first + count; ++i)
    if ((s.beatsFloor >> i & 1) && ta::detail::beatsScore(s.num[i], s.den[i], r.score)) {
      r.candidate = b;
      r.bin = s.code[i];
    }
}
inline void expectSameRecord(const Record& got, const Record& want, int trial, int m) {
  ASSERT_EQ(got.candidate, want.candidate) << "trial " << trial << ", " << m << " rows";
  ASSERT_EQ(got.bin, want.bin) << "trial " << trial << ", " << m << " rows";
  ASSERT_EQ(got.score, want.score) << "trial " << trial;
}

// A segmented call's boundaries, resolved in order (segment b: candidate b), give the last
// record of one sequential search from `start` over `columns`; unused slots beat nothing.
template <int S>
void expectSegmentsResolveAsTheSequentialSearch(const ta::detail::TinySegmentScores& scores,
                                                const std::vector<std::vector<Row>>& columns,
                                                int classes, double start, int trial) {
  const int candidates = int(columns.size());
  Record got{-1, -1, start};
  for (int b = 0; b < candidates; ++b)
    takeLanes(scores, b * S, S, b, got);
  expectSameRecord(got, sequentialSearch(columns, classes, start), trial, int(columns[0].size()));
  if (candidates * S < 64) {
    EXPECT_EQ(scores.beatsFloor >> (candidates * S), 0u) << "an unused slot beat the floor";
  }
}

// The unweighted forest of (x, y) is the general weighted search's with class weights of 1.
inline void expectTheGeneralSearchsForest(const ta::FeatureMatrix& x, const std::vector<int>& y,
                                          int classes, ta::ForestOptions o,
                                          const std::string& what) {
  ta::Forest fast, general;
  fast.train(x, y, classes, o);
  o.classWeights.assign(size_t(classes), 1.0);
  general.train(x, y, classes, o);
  EXPECT_EQ(fast.serialize(), general.serialize()) << what;
}

// n rows of random classes; column j carries the class when j == class (mod `period`), plus
// noise; the last column has `distinct` values only (many rows per code).
inline void classSignal(ta::Rng& rng, int n, int columns, int classes, int period, int distinct,
                        ta::FeatureMatrix& x, std::vector<int>& y) {
  x.resize(n, columns);
  y.assign(size_t(n), 0);
  for (int i = 0; i < n; ++i) {
    y[size_t(i)] = int(rng.below(uint32_t(classes)));
    for (int j = 0; j < columns; ++j)
      x(i, j) = float((j % period == y[size_t(i)] % period ? 1.0 : 0.0) + rng.normal());
    x(i, columns - 1) = float(rng.below(uint32_t(distinct)));
  }
}

}  // namespace
