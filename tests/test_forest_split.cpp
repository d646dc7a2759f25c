// The forest's split-search kernels (core/forest/split.hpp) against a brute-force search, and the
// three split paths of Forest::train growing the same trees.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "core/forest/forest.hpp"
#include "core/forest/binning.hpp"
#include "core/forest/split.hpp"
#include "core/random.hpp"

namespace {

using ta::detail::Boundary;
using ta::detail::NodeClasses;

struct Row {
  int code, cls, draws;
};

// A random node: m rows over `codes` codes (few codes = many rows per code), classes, draws 1..4.
std::vector<Row> randomNode(ta::Rng& rng, int m, int codes, int classes) {
  std::vector<Row> rows(static_cast<size_t>(m));
  const int offset = int(rng.below(uint32_t(256 - codes + 1)));
  for (Row& r : rows)
    r = {offset + int(rng.below(uint32_t(codes))), int(rng.below(uint32_t(classes))),
         1 + int(rng.below(4))};
  return rows;
}

// By definition: every boundary between distinct codes, score sum_l^2/n_l + sum_r^2/n_r, the
// first maximum.
Boundary bruteForce(const std::vector<Row>& rows, int classes) {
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

Node nodeOf(const std::vector<Row>& rows, int lanes) {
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

template <int L, typename Kernel>
Boundary runHistogram(const std::vector<Row>& rows, Kernel kernel, double floor = -1.0) {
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
  EXPECT_EQ(ta::detail::listOccupiedOfDraws(binDraws.data(), 256, codesOfDraws), n);
  EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
#if defined(TA_HAVE_AVX2_KERNEL)
  if (ta::detail::cpuHasAvx2()) {
    std::vector<uint8_t> seen(256 + 32, 0);
    for (const Row& r : rows)
      seen[size_t(r.code)] = 0xFF;
    EXPECT_EQ(ta::detail::listOccupiedOfSeen(seen.data(), 256, codesOfDraws), n);
    EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](uint8_t v) { return v == 0; }));
    if (ta::detail::cpuHasAvx512Presorted()) {
      // Every count of bins from the largest code on: a last step of 1 to 64 codes.
      const int bins =
          1 + std::max_element(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
                return a.code < b.code;
              })->code;
      for (int b = bins; b <= 256; b += 1 + b % 7) {
        for (const Row& r : rows)
          seen[size_t(r.code)] = 0xFF;
        std::fill(codesOfDraws, codesOfDraws + ta::detail::kOccupiedListSize, uint16_t(0xABCD));
        EXPECT_EQ(ta::detail::listOccupiedOfSeenAvx512(seen.data(), b, codesOfDraws), n) << b;
        EXPECT_TRUE(std::equal(codes, codes + n + ta::detail::kOccupiedPadding, codesOfDraws));
        EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](uint8_t v) { return v == 0; }));
      }
    }
  }
  // The AVX-512 sweep takes the left draws from the histogram's lanes: its caller leaves binDraws
  // zero.
  if (reinterpret_cast<const void*>(kernel) ==
      reinterpret_cast<const void*>(&ta::detail::sweepHistogramAvx512<16>))
    std::fill(binDraws.begin(), binDraws.end(), 0);
#endif
  const Boundary b = kernel(hist.data(), binDraws.data(), codes, n, node.classes, floor);
  for (int16_t h : hist)
    EXPECT_EQ(h, 0) << "the histogram must be all zero again";
  for (int32_t w : binDraws)
    EXPECT_EQ(w, 0);
  return b;
}

#if defined(TA_HAVE_AVX2_KERNEL)
// The ranked-sweep kernel: rows as (code << 8 | row) keys and per-row class vectors.
template <int L>
Boundary runRanked(const std::vector<Row>& rows) {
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
  return ta::detail::sweepRankedNodeAvx2<L>(keys.data(), m, rowClasses.data(), draws.data(),
                                            node.classes, -1.0);
}

// The tiny-node kernel reads each row's code from a column by row number: row q is row q here.
struct TinyColumns {
  std::vector<std::vector<uint8_t>> columns;  // each padded as BinnedData pads its codes
  std::vector<uint32_t> idx, classDraws;
  std::vector<const uint8_t*> pointers;
};

TinyColumns tinyColumns(const std::vector<std::vector<Row>>& candidates) {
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
Boundary runTiny(const std::vector<Row>& rows) {
  const TinyColumns t = tinyColumns({rows});
  const Node node = nodeOf(rows, L);
  return ta::detail::sweepTinyNodeAvx512<L>(t.pointers[0], t.idx.data(), t.classDraws.data(),
                                            int(rows.size()), node.classes, -1.0);
}
#endif

Boundary runSorted(std::vector<Row> rows, int classes, double floor = -1.0) {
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

void expectSame(const Boundary& got, const Boundary& want, const char* kernel, int trial) {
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
Record sequentialSearch(const std::vector<std::vector<Row>>& columns, int classes, double start) {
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
void expectSameRecord(const Record& got, const Record& want, int trial, int m) {
  ASSERT_EQ(got.candidate, want.candidate) << "trial " << trial << ", " << m << " rows";
  ASSERT_EQ(got.bin, want.bin) << "trial " << trial << ", " << m << " rows";
  ASSERT_EQ(got.score, want.score) << "trial " << trial;
}

TEST(ForestSplit, KernelsFindTheBruteForceBoundary) {
  ta::Rng rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    const int classes = 2 + int(rng.below(31));  // 2..32
    const int m = 1 + int(rng.below(trial % 4 == 0 ? 600 : 70));
    const int codes = 1 + int(rng.below(trial % 3 == 0 ? 4 : 256));
    const std::vector<Row> rows = randomNode(rng, m, codes, classes);
    const Boundary want = bruteForce(rows, classes);
    expectSame(runSorted(rows, classes), want, "sorted keys", trial);
#if defined(TA_HAVE_AVX2_KERNEL)
    if (m <= ta::detail::kRankedSweepMaxRows && ta::detail::cpuHasAvx2()) {
      if (classes <= 16) expectSame(runRanked<16>(rows), want, "ranked sweep 16", trial);
      expectSame(runRanked<32>(rows), want, "ranked sweep 32", trial);
    }
    if (m <= ta::detail::kTinyNodeMaxRows && ta::detail::cpuHasAvx512()) {  // draws 1..4: in range
      if (classes <= 16) expectSame(runTiny<16>(rows), want, "tiny node 16", trial);
      expectSame(runTiny<32>(rows), want, "tiny node 32", trial);
    }
#endif
    if (classes <= 16) {
      expectSame(runHistogram<16>(rows, ta::detail::sweepHistogram<16>), want, "sse2 16", trial);
#if defined(TA_HAVE_AVX2_KERNEL)
      if (ta::detail::cpuHasAvx2())
        expectSame(runHistogram<16>(rows, ta::detail::sweepHistogramAvx2<16>), want, "avx2 16",
                   trial);
      if (ta::detail::cpuHasAvx512())
        expectSame(runHistogram<16>(rows, ta::detail::sweepHistogramAvx512<16>), want, "avx512 16",
                   trial);
#endif
    }
    expectSame(runHistogram<32>(rows, ta::detail::sweepHistogram<32>), want, "sse2 32", trial);
#if defined(TA_HAVE_AVX2_KERNEL)
    if (ta::detail::cpuHasAvx2())
      expectSame(runHistogram<32>(rows, ta::detail::sweepHistogramAvx2<32>), want, "avx2 32",
                 trial);
#endif
  }
}

TEST(ForestSplit, FloorKeepsTheEarlierCandidate) {
  // Two codes, perfectly separating: score = total. A floor at that score is not beaten.
  const std::vector<Row> rows = {{3, 0, 2}, {9, 1, 3}};
  const Boundary free = runSorted(rows, 2);
  ASSERT_EQ(free.bin, 3);
  EXPECT_DOUBLE_EQ(free.score, 5.0);
  const Node node = nodeOf(rows, 2);
  std::vector<uint32_t> keys = {3u << 24 | 0u << 16 | 2u, 9u << 24 | 1u << 16 | 3u};
  std::vector<int64_t> left(2, 0);
  EXPECT_EQ(ta::detail::sweepSortedKeys(keys.data(), 2, node.classes, left.data(), 5.0).bin, -1);
}

// Whether a node's best boundary score is reached by more than one boundary (exactly, as the
// kernels score them).
bool bestScoreTies(const std::vector<Row>& rows, int classes) {
  const Node node = nodeOf(rows, classes);
  std::vector<double> scores;
  for (int cut = 0; cut < 255; ++cut) {
    if (std::none_of(rows.begin(), rows.end(), [&](const Row& r) { return r.code == cut; }))
      continue;  // the same boundary as the cut below it
    std::vector<int64_t> left(size_t(classes), 0);
    int64_t nLeft = 0;
    for (const Row& r : rows)
      if (r.code <= cut) {
        left[size_t(r.cls)] += r.draws;
        nLeft += r.draws;
      }
    if (nLeft == 0 || nLeft == node.classes.total) continue;
    int64_t sumLeftSq = 0, dot = 0;
    for (int k = 0; k < classes; ++k) {
      sumLeftSq += left[size_t(k)] * left[size_t(k)];
      dot += left[size_t(k)] * node.count[size_t(k)];
    }
    double score = -1;
    ta::detail::improves(sumLeftSq, dot, nLeft, node.classes, score);
    scores.push_back(score);
  }
  if (scores.empty()) return false;
  const double best = *std::max_element(scores.begin(), scores.end());
  return std::count(scores.begin(), scores.end(), best) > 1;
}

#if defined(TA_HAVE_AVX2_KERNEL)
// The AVX2 histogram sweep scores every boundary first and takes only those near the largest
// score: the same boundary and the same score bits as the sequential sweep, with exact ties
// (few codes, two or three classes: mirrored boundaries score alike) and floors at, just
// below and just above a score the node reaches.
TEST(ForestSplit, HistogramSweepTakesTheSequentialRecord) {
  if (!ta::detail::cpuHasAvx2()) GTEST_SKIP() << "no AVX2";
  ta::Rng rng(29);
  int ties = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int classes = 2 + int(rng.below(trial % 2 == 0 ? 2 : 15));
    const int m = 2 + int(rng.below(trial % 5 == 0 ? 500 : 90));
    const int codes = 2 + int(rng.below(trial % 3 == 0 ? 6 : 255));
    const int half = codes / 2;  // codes of the mirror image: < 2 * half <= 256
    std::vector<Row> rows = randomNode(rng, m, half, classes);
    if (trial % 3 != 0) {  // the node and its mirror image: every boundary has a twin
      const int lowest = std::min_element(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
                           return a.code < b.code;
                         })->code;
      for (Row& r : rows)
        r.code -= lowest;  // now < half
      for (size_t i = 0, n = rows.size(); i < n; ++i)
        rows.push_back({2 * half - 1 - rows[i].code, rows[i].cls, rows[i].draws});
    }
    const Boundary free = runSorted(rows, classes);
    std::vector<double> floors = {-1.0};
    if (free.bin >= 0)
      floors.insert(floors.end(), {free.score, std::nextafter(free.score, 0.0),
                                   std::nextafter(free.score, 1e300), free.score * 0.999});
    for (double floor : floors) {
      const Boundary want = runSorted(rows, classes, floor);
      const Boundary got16 = runHistogram<16>(rows, ta::detail::sweepHistogramAvx2<16>, floor);
      const Boundary got32 = runHistogram<32>(rows, ta::detail::sweepHistogramAvx2<32>, floor);
      if (ta::detail::cpuHasAvx512()) {
        const Boundary got = runHistogram<16>(rows, ta::detail::sweepHistogramAvx512<16>, floor);
        ASSERT_EQ(got.bin, want.bin) << "avx512, trial " << trial << ", floor " << floor;
        ASSERT_EQ(got.score, want.score) << "avx512, trial " << trial << ", floor " << floor;
      }
      ASSERT_EQ(got16.bin, want.bin) << "trial " << trial << ", floor " << floor;
      ASSERT_EQ(got16.score, want.score) << "trial " << trial << ", floor " << floor;
      ASSERT_EQ(got32.bin, want.bin) << "trial " << trial;
      ASSERT_EQ(got32.score, want.score) << "trial " << trial;
    }
    ties += bestScoreTies(rows, classes);
  }
  EXPECT_GT(ties, 50) << "the nodes must hold exact ties of the best score";
}
#endif

#if defined(TA_HAVE_AVX2_KERNEL)
// The forest scores up to seven candidate columns of a tiny node at once against the floor it had
// before them, then resolves them in order: the same boundaries and scores as one sequential
// search, whose floor rises from candidate to candidate.
template <int L>
void expectBatchIsSequential(ta::Rng& rng, int trial) {
  constexpr int kMostBatch = 7;  // the forest's, for nodes of up to 16 rows; 6 for more
  const int m = 1 + int(rng.below(uint32_t(ta::detail::kTinyNodeMaxRows)));
  const int batch = m <= 16 ? kMostBatch : kMostBatch - 1;
  const int classes = 2 + int(rng.below(uint32_t(L - 1)));
  const int codes = 1 + int(rng.below(trial % 3 == 0 ? 4 : 256));
  std::vector<Row> node = randomNode(rng, m, codes, classes);
  for (Row& r : node)
    r.draws = 1 + int(rng.below(ta::detail::kTinyNodeMaxDraws));
  std::vector<std::vector<Row>> candidates(batch, node);
  for (auto& rows : candidates)
    for (Row& r : rows)
      r.code = int(rng.below(uint32_t(codes)));
  const TinyColumns t = tinyColumns(candidates);
  const Node counts = nodeOf(node, L);
  const double start = trial % 2 == 0 ? -1.0 : double(counts.classes.total) * 0.8;
  ta::detail::TinyNodeScores scores[kMostBatch];
  const auto score = [&](auto kernel) {
    kernel(t.pointers.data(), t.idx.data(), t.classDraws.data(), m, counts.classes, start, scores);
  };
  if (m <= 16)
    score(ta::detail::scoreTinyNodeAvx512<L, kMostBatch, 16>);
  else if (m <= 32)
    score(ta::detail::scoreTinyNodeAvx512<L, kMostBatch - 1, 32>);
  else if (m <= 48)
    score(ta::detail::scoreTinyNodeAvx512<L, kMostBatch - 1, 48>);
  else
    score(ta::detail::scoreTinyNodeAvx512<L, kMostBatch - 1, 64>);
  Record got{-1, -1, start};
  for (int b = 0; b < batch; ++b)
    takeLanes(scores[b], 0, ta::detail::kTinyNodeMaxRows, b, got);
  expectSameRecord(got, sequentialSearch(candidates, classes, start), trial, m);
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

// Nodes of up to 8 rows score 2 or 4 candidates a register (scoreSegmentedTinyNodeAvx512):
// resolved in order, the same last record as one sequential search, for any number of candidates
// and registers, in a node's first call (every boundary above the floor) and in later ones.
template <int L, int S, int G, bool First>
void expectSegmentsAreSequential(ta::Rng& rng, int trial) {
  const int classes = 2 + int(rng.below(uint32_t(L - 1)));
  const int m = 2 + int(rng.below(uint32_t(S - 1)));  // 2..S
  const int codes = 1 + int(rng.below(trial % 3 == 0 ? 3 : 256));
  std::vector<Row> node = randomNode(rng, m, codes, classes);
  for (Row& r : node)
    r.draws = 1 + int(rng.below(ta::detail::kTinyNodeMaxDraws));
  constexpr int kSlots = 16 / S * G;
  const int candidates = 1 + int(rng.below(kSlots));
  std::vector<std::vector<Row>> columns(size_t(candidates), node);
  std::vector<uint8_t> codesOf(size_t(candidates * m) + ta::detail::kCodePadding, 0);
  int32_t offset[kSlots] = {};
  for (int b = 0; b < candidates; ++b) {
    offset[b] = b * m;
    for (int q = 0; q < m; ++q) {
      columns[size_t(b)][size_t(q)].code = int(rng.below(uint32_t(codes)));
      codesOf[size_t(b * m + q)] = uint8_t(columns[size_t(b)][size_t(q)].code);
    }
  }
  const TinyColumns t = tinyColumns({node});  // rows 0..m-1 and their classes and draws
  const Node counts = nodeOf(node, L);
  const double start =
      First || trial % 2 == 0 ? -1.0 : double(counts.classes.total) * (0.5 + 0.1 * (trial % 5));
  ta::detail::TinySegmentScores scores;
  ta::detail::scoreSegmentedTinyNodeAvx512<L, S, G>(codesOf.data(), offset, candidates,
                                                    t.idx.data(), t.classDraws.data(), m,
                                                    counts.classes, start, &scores);
  expectSegmentsResolveAsTheSequentialSearch<S>(scores, columns, classes, start, trial);
}

TEST(ForestSplit, SegmentedTinyNodesAreTheSequentialSearch) {
  if (!ta::detail::cpuHasAvx512()) GTEST_SKIP() << "this CPU has no AVX-512";
  ta::Rng rng(31);
  for (int trial = 0; trial < 200; ++trial) {
    expectSegmentsAreSequential<16, 4, 1, true>(rng, trial);
    expectSegmentsAreSequential<32, 8, 1, true>(rng, trial);
    expectSegmentsAreSequential<16, 4, 1, false>(rng, trial);
    expectSegmentsAreSequential<16, 8, 3, false>(rng, trial);
    expectSegmentsAreSequential<32, 4, 4, false>(rng, trial);
    expectSegmentsAreSequential<32, 8, 2, true>(rng, trial);
  }
}

// A presorted tree (ta::detail::PresortedTree) of random codes in kFeatures columns, drawing up to
// 64 (Words 1) or 127 distinct rows of at most 128, and a node of some of them.
constexpr int kPresortedFeatures = 6;
struct PresortedCase {
  int rows = 0;
  ta::detail::BinnedData data;
  std::vector<int> cls;
  std::vector<uint32_t> draws;  // per data row, 0: not drawn
  std::vector<uint32_t> drawn;  // the data row of each local row
  ta::detail::PresortedTree tree;
  ta::detail::LocalRows node{{0, 0}};
  std::vector<int> nodeRows;  // data rows
  uint8_t code(int f, int row) const { return data.codes[size_t(f * rows + row)]; }
  // Candidate column f of the node, and its tree order and codes.
  std::vector<Row> column(int f) const {
    std::vector<Row> out;
    for (int i : nodeRows)
      out.push_back({int(code(f, i)), cls[size_t(i)], int(draws[size_t(i)])});
    return out;
  }
  const uint8_t* order(int f) const {
    return tree.order.data() + size_t(f) * ta::detail::kPresortedStride;
  }
  const uint8_t* orderCodes(int f) const {
    return tree.codes.data() + size_t(f) * ta::detail::kPresortedStride;
  }
};

template <int Words>
void makePresortedCase(ta::Rng& rng, int trial, int classes, int codes, int mostNodeRows,
                       PresortedCase& t) {
  const int most = Words == 1 ? 64 : ta::detail::kPresortedTreeRows;
  t.rows = (Words == 1 ? 1 : 66) +
           int(rng.below(uint32_t(ta::detail::kPresortedRows - (Words == 1 ? 0 : 65))));
  const int rows = t.rows;
  ta::detail::BinnedData& data = t.data;
  data.rows = rows;
  data.features = kPresortedFeatures;
  data.codes.assign(size_t(rows * kPresortedFeatures) + ta::detail::kCodePadding, 0);
  for (size_t i = 0; i < size_t(rows * kPresortedFeatures); ++i)
    data.codes[i] = uint8_t(rng.below(uint32_t(codes)));
  t.cls.assign(size_t(rows), 0);
  t.draws.assign(size_t(rows), 0);
  for (int& c : t.cls)
    c = int(rng.below(uint32_t(classes)));
  // The forest's order of each column (by code, ties by row), padded as binRows pads it.
  const size_t stride = ta::detail::kPresortedRows;
  data.orderedRows.assign(stride * kPresortedFeatures, stride - 1);
  data.orderedCodes.assign(stride * kPresortedFeatures, 0xFF);
  for (int f = 0; f < kPresortedFeatures; ++f) {
    std::vector<int> order(static_cast<size_t>(rows));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return t.code(f, a) < t.code(f, b); });
    for (int k = 0; k < rows; ++k) {
      data.orderedRows[size_t(f) * stride + size_t(k)] = uint8_t(order[size_t(k)]);
      data.orderedCodes[size_t(f) * stride + size_t(k)] = t.code(f, order[size_t(k)]);
    }
  }
  // The tree: distinct rows (more than 64 of them when wide), each drawn 1..7 times.
  for (int i = 0; i < rows && int(t.drawn.size()) < most; ++i)
    if (Words == 2 || rng.below(3) != 0) {
      t.draws[size_t(i)] = 1 + rng.below(ta::detail::kTinyNodeMaxDraws);
      t.drawn.push_back(uint32_t(i));
    }
  if (t.drawn.empty()) return;
  const ta::detail::LocalRows all =
      ta::detail::presortTree(data, t.drawn.data(), uint32_t(t.drawn.size()), t.cls.data(), classes,
                              t.draws.data(), t.tree);
  ASSERT_EQ(__builtin_popcountll(all.word[0]) + __builtin_popcountll(all.word[1]),
            int(t.drawn.size()));
  // A node: at most mostNodeRows of the tree's rows.
  const bool dense = trial % 4 == 0 || mostNodeRows < 16;
  for (size_t j = 0; j < t.drawn.size() && int(t.nodeRows.size()) < mostNodeRows; ++j)
    if (dense ? rng.below(4) == 0 || mostNodeRows >= 16 : rng.below(2) == 0) {
      t.node.word[j / 64] |= uint64_t(1) << (j % 64);
      t.nodeRows.push_back(int(t.drawn[j]));
    }
}

// For a random node of at most 64 rows, the presorted kernels give what the sorted keys give,
// presortedNodeCounts its class counts, and splitNodeRows the node's rows at or below a code and
// above it; the tree order of a column lists its drawn rows by code.
template <int L, int Words>
void expectPresortedIsSorted(ta::Rng& rng, int trial) {
  constexpr int kFeatures = kPresortedFeatures, kBatch = 7;
  const int classes = 2 + int(rng.below(uint32_t(L - 1)));
  const int codes = 1 + int(rng.below(trial % 3 == 0 ? 4 : 256));
  PresortedCase t;
  makePresortedCase<Words>(rng, trial, classes, codes, 64, t);
  if (t.nodeRows.empty()) return;
  const size_t stride = ta::detail::kPresortedRows;
  const size_t u = t.drawn.size();
  // Each column's tree order: its drawn rows, by code.
  for (int f = 0; f < kFeatures; ++f) {
    std::vector<int> want;
    for (size_t k = 0; k < size_t(t.rows); ++k) {
      const uint8_t row = t.data.orderedRows[size_t(f) * stride + k];
      if (t.draws[row] > 0) want.push_back(int(t.tree.localOf[row]));
    }
    for (size_t k = 0; k < ta::detail::kPresortedStride; ++k) {
      ASSERT_EQ(int(t.order(f)[k]), k < u ? want[k] : 127) << "trial " << trial << " column " << f;
      ASSERT_EQ(int(t.orderCodes(f)[k]),
                k < u ? int(t.code(f, int(t.drawn[size_t(want[k])]))) : 0xFF);
    }
  }
  const ta::detail::PresortedTree& tree = t.tree;
  const ta::detail::LocalRows& member = t.node;
  const int m = int(t.nodeRows.size());
  std::vector<std::vector<Row>> candidates(kBatch);
  const uint8_t* order[kBatch];
  const uint8_t* orderCodes[kBatch];
  for (int b = 0; b < kBatch; ++b) {
    const int f = int(rng.below(kFeatures));
    candidates[size_t(b)] = t.column(f);
    order[b] = t.order(f);
    orderCodes[b] = t.orderCodes(f);
    const int bin = int(rng.below(uint32_t(codes)));
    ta::detail::LocalRows left, right;
    ta::detail::splitNodeRows(t.data.codes.data() + size_t(f * t.rows), tree, bin, member, &left,
                              &right);
    for (size_t j = 0; j < u; ++j) {
      const uint64_t inNode = (member.word[j / 64] >> (j % 64)) & 1;
      const uint64_t atMost = t.code(f, int(t.drawn[j])) <= bin;
      ASSERT_EQ((left.word[j / 64] >> (j % 64)) & 1, inNode & atMost)
          << "trial " << trial << " column " << f << " bin " << bin << " local row " << j;
      ASSERT_EQ((right.word[j / 64] >> (j % 64)) & 1, inNode & (1 - atMost))
          << "trial " << trial << " column " << f << " bin " << bin << " local row " << j;
    }
  }
  const Node counts = nodeOf(candidates[0], L);
  std::vector<int32_t> nodeCount(static_cast<size_t>(L), -1);
  const ta::detail::PresortedNode n =
      ta::detail::presortedNodeCounts<L, Words>(tree, member, nodeCount.data());
  EXPECT_EQ(nodeCount, counts.count) << "trial " << trial;
  EXPECT_EQ(n.total, counts.classes.total);
  EXPECT_EQ(n.sumSq, counts.classes.sumSq);
  EXPECT_EQ(n.rows, m);
  for (int k = 0; k < L; ++k)
    EXPECT_EQ((n.classes >> k) & 1, uint32_t(counts.count[size_t(k)] > 0));
  const double start = trial % 2 == 0 ? -1.0 : double(counts.classes.total) * 0.8;
  // The first candidate alone, then as many as the forest scores at once (7, 6, 3 and 3).
  ta::detail::TinyNodeScores first, batch[kBatch];
  const int batched = m > 32 ? 3 : m > 16 ? 6 : kBatch;
  const auto score = [&](auto one, auto many) {
    one(order, orderCodes, member, tree, m, counts.classes, start, &first);
    many(order, orderCodes, member, tree, m, counts.classes, start, batch);
  };
  using ta::detail::scorePresortedTinyNodeAvx512;
  if (m <= 16)
    score(scorePresortedTinyNodeAvx512<L, 1, 16, Words>,
          scorePresortedTinyNodeAvx512<L, kBatch, 16, Words>);
  else if (m <= 32)
    score(scorePresortedTinyNodeAvx512<L, 1, 32, Words>,
          scorePresortedTinyNodeAvx512<L, 6, 32, Words>);
  else if (m <= 48 && trial % 4 != 0)  // and 1 in 4 take the kernel of 64 rows
    score(scorePresortedTinyNodeAvx512<L, 1, 48, Words>,
          scorePresortedTinyNodeAvx512<L, 3, 48, Words>);
  else
    score(scorePresortedTinyNodeAvx512<L, 1, 64, Words>,
          scorePresortedTinyNodeAvx512<L, 3, 64, Words>);
  const Boundary alone = runSorted(candidates[0], classes, start);
  const Boundary got = ta::detail::bestTinyNodeBoundary(first, counts.classes, start);
  ASSERT_EQ(got.bin, alone.bin) << "trial " << trial << ", first candidate of " << m << " rows";
  ASSERT_EQ(got.score, alone.score) << "trial " << trial;
  Record all{-1, -1, start};
  for (int b = 0; b < batched; ++b)
    takeLanes(batch[b], 0, ta::detail::kTinyNodeMaxRows, b, all);
  candidates.resize(size_t(batched));
  expectSameRecord(all, sequentialSearch(candidates, classes, start), trial, m);
}

// Nodes of up to 8 rows of a presorted tree (scorePresortedSegmentsAvx512): as
// expectSegmentsAreSequential, the last record of the sequential search.
template <int L, int S, int G, bool First, int Words>
void expectPresortedSegmentsAreSequential(ta::Rng& rng, int trial) {
  const int classes = 2 + int(rng.below(uint32_t(L - 1)));
  const int codes = 1 + int(rng.below(trial % 3 == 0 ? 3 : 256));
  PresortedCase t;
  makePresortedCase<Words>(rng, trial, classes, codes, 2 + int(rng.below(S - 1)), t);
  const int m = int(t.nodeRows.size());
  if (m < 2) return;
  constexpr int kSlots = 16 / S * G;
  const int candidates = 1 + int(rng.below(kSlots));
  std::vector<std::vector<Row>> columns;
  const uint8_t* order[kSlots];
  const uint8_t* orderCodes[kSlots];
  for (int b = 0; b < candidates; ++b) {
    const int f = int(rng.below(kPresortedFeatures));
    columns.push_back(t.column(f));
    order[b] = t.order(f);
    orderCodes[b] = t.orderCodes(f);
  }
  const Node counts = nodeOf(columns[0], L);
  const double start =
      First || trial % 2 == 0 ? -1.0 : double(counts.classes.total) * (0.5 + 0.1 * (trial % 5));
  ta::detail::TinySegmentScores scores;
  ta::detail::scorePresortedSegmentsAvx512<L, S, G, Words>(
      order, orderCodes, candidates, t.node, t.tree, m, counts.classes, start, &scores);
  expectSegmentsResolveAsTheSequentialSearch<S>(scores, columns, classes, start, trial);
}

// For a random node of 65 to 127 rows of a wide presorted tree, scorePresortedWideNodeAvx512
// gives what the sorted keys give: a node's first candidate, then the others against the best so
// far, one a call. The kernel is the smallest that fits the node (or, every other trial, the one
// of 127 rows).
template <int L, int Rows>
void scoreWide(const PresortedCase& t, int f, int m, const ta::detail::NodeClasses& node,
               double floor, ta::detail::WideNodeScores* scores) {
  ta::detail::scorePresortedWideNodeAvx512<L, Rows>(t.order(f), t.orderCodes(f), t.node, t.tree, m,
                                                    node, floor, scores);
}
template <int L>
void expectWidePresortedIsSorted(ta::Rng& rng, int trial) {
  const int classes = 2 + int(rng.below(uint32_t(L - 1)));
  const int codes = 1 + int(rng.below(trial % 3 == 0 ? 8 : 256));
  PresortedCase t;
  makePresortedCase<2>(rng, trial, classes, codes, ta::detail::kPresortedTreeRows, t);
  const int m = int(t.nodeRows.size());
  if (m <= ta::detail::kTinyNodeMaxRows) return;
  const Node counts = nodeOf(t.column(0), L);
  double floorWanted = trial % 2 == 0 ? -1.0 : double(counts.classes.total) * 0.8;
  double floorGot = floorWanted;
  ta::detail::WideNodeScores scores;
  for (int k = 0; k < 4; ++k) {
    const int f = int(rng.below(kPresortedFeatures));
    const Boundary want = runSorted(t.column(f), classes, floorWanted);
    const int rows = trial % 2 == 0 ? 128 : m <= 80 ? 80 : m <= 96 ? 96 : 128;
    const auto score = rows == 80   ? scoreWide<L, 80>
                       : rows == 96 ? scoreWide<L, 96>
                                    : scoreWide<L, 128>;
    score(t, f, m, counts.classes, floorGot, &scores);
    Record got{-1, -1, floorGot};
    takeLanes(scores, 0, ta::detail::kWideNodeLanes, 0, got);
    ASSERT_EQ(got.bin, want.bin) << "trial " << trial << " candidate " << k << ", " << m << " rows";
    ASSERT_EQ(got.score, want.score) << "trial " << trial << " candidate " << k;
    floorWanted = want.score;
    floorGot = got.score;
  }
}

TEST(ForestSplit, PresortedTreesScoreAsTheSortedKeys) {
  if (!ta::detail::cpuHasAvx512Presorted())
    GTEST_SKIP() << "this CPU has no AVX-512 VBMI2 and BITALG";
  ta::Rng rng(37);
  for (int trial = 0; trial < 300; ++trial) {
    expectPresortedIsSorted<16, 1>(rng, trial);
    expectPresortedIsSorted<32, 1>(rng, trial);
    expectPresortedIsSorted<16, 2>(rng, trial);
    expectPresortedIsSorted<32, 2>(rng, trial);
    expectPresortedSegmentsAreSequential<16, 4, 1, true, 1>(rng, trial);
    expectPresortedSegmentsAreSequential<32, 8, 1, true, 2>(rng, trial);
    expectPresortedSegmentsAreSequential<16, 8, 3, false, 1>(rng, trial);
    expectPresortedSegmentsAreSequential<32, 4, 4, false, 2>(rng, trial);
    expectPresortedSegmentsAreSequential<16, 8, 2, true, 2>(rng, trial);
    expectWidePresortedIsSorted<16>(rng, trial);
    expectWidePresortedIsSorted<32>(rng, trial);
  }
}

TEST(ForestSplit, TinyNodeBatchIsTheSequentialSearch) {
  if (!ta::detail::cpuHasAvx512()) GTEST_SKIP() << "this CPU has no AVX-512";
  ta::Rng rng(29);
  for (int trial = 0; trial < 300; ++trial) {
    expectBatchIsSequential<16>(rng, trial);
    expectBatchIsSequential<32>(rng, trial);
  }
}
#endif

// The unweighted forest of (x, y) is the general weighted search's with class weights of 1.
void expectTheGeneralSearchsForest(const ta::FeatureMatrix& x, const std::vector<int>& y,
                                   int classes, ta::ForestOptions o, const std::string& what) {
  ta::Forest fast, general;
  fast.train(x, y, classes, o);
  o.classWeights.assign(size_t(classes), 1.0);
  general.train(x, y, classes, o);
  EXPECT_EQ(fast.serialize(), general.serialize()) << what;
}

// n rows of random classes; column j carries the class when j == class (mod `period`), plus
// noise; the last column has `distinct` values only (many rows per code).
void classSignal(ta::Rng& rng, int n, int columns, int classes, int period, int distinct,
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

// The vectorised partition of a split node: the stable partition, and the class-draw bits every
// row and any row of each side has, for nodes of 1 to 100 rows (whole and partial registers).
TEST(ForestSplit, PartitionIsTheStablePartition) {
  if (!ta::detail::cpuHasAvx512()) GTEST_SKIP() << "this CPU has no AVX-512";
  ta::Rng rng(11);
  std::vector<uint8_t> column(300 + ta::detail::kCodePadding);
  for (uint8_t& code : column)
    code = uint8_t(rng.below(40));
  for (uint32_t m = 1; m <= 100; ++m) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<uint32_t> rows(m), classDraws(m);
      for (uint32_t j = 0; j < m; ++j) {
        rows[j] = uint32_t(rng.below(300));
        classDraws[j] = uint32_t(rng.below(trial == 0 ? 1 : 9)) << ta::detail::kKeyClassShift |
                        (1 + uint32_t(rng.below(3)));
      }
      const int bin = int(rng.below(40));
      std::vector<uint32_t> wantRows, wantClassDraws;
      uint32_t all[2] = {~0u, ~0u}, any[2] = {0, 0};
      for (int side = 0; side < 2; ++side)
        for (uint32_t j = 0; j < m; ++j)
          if ((column[rows[j]] <= bin) == (side == 0)) {
            wantRows.push_back(rows[j]);
            wantClassDraws.push_back(classDraws[j]);
            all[side] &= classDraws[j];
            any[side] |= classDraws[j];
          }
      const uint32_t wantLeft = uint32_t(
          std::count_if(rows.begin(), rows.end(), [&](uint32_t r) { return column[r] <= bin; }));
      // One guard word past the node: the kernel must not write it.
      rows.push_back(0xDEADBEEF);
      classDraws.push_back(0xDEADBEEF);
      std::vector<uint32_t> right(m), rightClassDraws(m);
      const ta::detail::PartitionedNode got =
          ta::detail::partitionNodeAvx512(column.data(), bin, rows.data(), classDraws.data(), m,
                                          right.data(), rightClassDraws.data());
      const std::string where = "m " + std::to_string(m) + " trial " + std::to_string(trial);
      EXPECT_EQ(got.left, wantLeft) << where;
      EXPECT_EQ(std::vector<uint32_t>(rows.begin(), rows.end() - 1), wantRows) << where;
      EXPECT_EQ(std::vector<uint32_t>(classDraws.begin(), classDraws.end() - 1), wantClassDraws)
          << where;
      EXPECT_EQ(rows.back(), 0xDEADBEEF) << where;
      EXPECT_EQ(classDraws.back(), 0xDEADBEEF) << where;
      EXPECT_EQ(got.allLeft, all[0]) << where;
      EXPECT_EQ(got.anyLeft, any[0]) << where;
      EXPECT_EQ(got.allRight, all[1]) << where;
      EXPECT_EQ(got.anyRight, any[1]) << where;
    }
  }
}

// Unweighted forests take the histogram kernel (<= 32 classes) or the sorted-key kernel (more
// classes); class weights of 1 take the general weighted search. All must grow the same trees.
TEST(ForestSplit, EverySplitPathGrowsTheSameForest) {
  for (int classes : {9, 26, 40}) {
    ta::Rng rng(static_cast<uint64_t>(classes));
    ta::FeatureMatrix x;
    std::vector<int> y;
    classSignal(rng, 900, 12, classes, 5, 6, x, y);
    ta::ForestOptions o;
    o.trees = 20;
    o.threads = 1;
    expectTheGeneralSearchsForest(x, y, classes, o, std::to_string(classes) + " classes");
  }
}

// Forests of at most 128 rows grow their trees (of at most 64 distinct rows, and of more: 128
// rows draw ~81) as presorted trees (core/forest/split.hpp): the same trees as the general search.
TEST(ForestSplit, PresortedTreesAreTheTreesOfTheGeneralSearch) {
  for (int classes : {9, 26}) {
    for (int n : {20, 75, 100, 128}) {
      ta::Rng rng(static_cast<uint64_t>(classes * 1000 + n));
      ta::FeatureMatrix x;
      std::vector<int> y;
      classSignal(rng, n, 10, classes, 4, 3, x, y);
      ta::ForestOptions o;
      o.trees = 60;
      o.threads = 1;
      expectTheGeneralSearchsForest(
          x, y, classes, o, std::to_string(classes) + " classes, " + std::to_string(n) + " rows");
    }
  }
}

TEST(ForestSplit, MoreThan65535RowsGrowTheSameTreesOnEveryPath) {
  // Draw counts are packed in 16 bits; beyond 65,535 rows the fast path checks the largest
  // draw count instead of the row count, and nodes above 32,767 draws take the sorted keys.
  ta::Rng rng(5);
  const int n = 70000;
  ta::FeatureMatrix x(n, 3);
  std::vector<int> y(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    y[size_t(i)] = int(rng.below(4));
    for (int j = 0; j < 3; ++j)
      x(i, j) = float((j == y[size_t(i)] % 3 ? 1.0 : 0.0) + rng.normal());
  }
  ta::ForestOptions o;
  o.trees = 2;
  o.threads = 1;
  o.maxDepth = 6;
  expectTheGeneralSearchsForest(x, y, 4, o, "70,000 rows");
}

}  // namespace
