// The forest's split-search kernels of every instruction-set level up to the one in use, against
// a brute-force search and the sequential search they stand for, and the split paths of
// Forest::train growing the same trees. (The presorted trees' kernels: test_forest_presorted.cpp.)
#include "tests/forest_kernel_cases.hpp"

namespace {

TEST(ForestSplit, KernelsFindTheBruteForceBoundary) {
  ta::Rng rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    const int classes = 2 + int(rng.below(31));  // 2..32
    const int m = 1 + int(rng.below(trial % 4 == 0 ? 600 : 70));
    const int codes = 1 + int(rng.below(trial % 3 == 0 ? 4 : 256));
    const std::vector<Row> rows = randomNode(rng, m, codes, classes);
    const Boundary want = bruteForce(rows, classes);
    expectSame(runSorted(rows, classes), want, "sorted keys", trial);
    if (m <= ta::detail::kRankedSweepMaxRows && atLeast(Isa::Avx2)) {
      if (classes <= 16) expectSame(runRanked<16>(rows), want, "ranked sweep 16", trial);
      expectSame(runRanked<32>(rows), want, "ranked sweep 32", trial);
    }
    if (m <= ta::detail::kTinyNodeMaxRows && atLeast(Isa::Avx512)) {  // draws 1..4: in range
      if (classes <= 16) expectSame(runTiny<16>(rows), want, "tiny node 16", trial);
      expectSame(runTiny<32>(rows), want, "tiny node 32", trial);
    }
    if (classes <= 16) {
      for (Isa level : {Isa::Portable, Isa::Avx2, Isa::Avx512})
        if (atLeast(level))
          expectSame(runHistogram<16>(rows, tableAt(level).lanes16.histogram), want,
                     ta::isaName(level), trial);
    }
    for (Isa level : {Isa::Portable, Isa::Avx2})
      if (atLeast(level))
        expectSame(runHistogram<32>(rows, tableAt(level).lanes32.histogram), want,
                   ta::isaName(level), trial);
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

// The AVX2 histogram sweep scores every boundary first and takes only those near the largest
// score: the same boundary and the same score bits as the sequential sweep, with exact ties
// (few codes, two or three classes: mirrored boundaries score alike) and floors at, just
// below and just above a score the node reaches.
TEST(ForestSplit, HistogramSweepTakesTheSequentialRecord) {
  if (!atLeast(Isa::Avx2)) GTEST_SKIP() << "no AVX2";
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
      const ta::detail::KernelTable& avx2 = tableAt(Isa::Avx2);
      const Boundary got16 = runHistogram<16>(rows, avx2.lanes16.histogram, floor);
      const Boundary got32 = runHistogram<32>(rows, avx2.lanes32.histogram, floor);
      if (atLeast(Isa::Avx512)) {
        const Boundary got = runHistogram<16>(rows, tableAt(Isa::Avx512).lanes16.histogram, floor);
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

// The forest scores up to seven candidate columns of a tiny node at once against the floor it had
// before them, then resolves them in order: the same boundaries and scores as one sequential
// search, whose floor rises from candidate to candidate.
template <int L>
void expectBatchIsSequential(ta::Rng& rng, int trial) {
  constexpr int kMostBatch = ta::detail::kTinyNodeMostCandidates;
  const int m = 1 + int(rng.below(uint32_t(ta::detail::kTinyNodeMaxRows)));
  // As many as the forest scores at once: 7 candidates of up to 16 rows, 6 of 32, 3 of 64.
  const int registers = tinyNodeRegisters(m);
  const int batch = registers == 1   ? kMostBatch
                    : registers == 2 ? kMostBatch - 1
                                     : ta::detail::kLargeTinyNodeMostCandidates;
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
  tableAt(Isa::Avx512)
      .forLanes(L)
      ->tinyNode(registers, batch)(t.pointers.data(), t.idx.data(), t.classDraws.data(), m,
                                   counts.classes, start, scores);
  Record got{-1, -1, start};
  for (int b = 0; b < batch; ++b)
    takeLanes(scores[b], 0, ta::detail::kTinyNodeMaxRows, b, got);
  expectSameRecord(got, sequentialSearch(candidates, classes, start), trial, m);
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
  tableAt(Isa::Avx512)
      .forLanes(L)
      ->segmentedNode(S, G)(codesOf.data(), offset, candidates, t.idx.data(), t.classDraws.data(),
                            m, counts.classes, start, &scores);
  expectSegmentsResolveAsTheSequentialSearch<S>(scores, columns, classes, start, trial);
}

TEST(ForestSplit, SegmentedTinyNodesAreTheSequentialSearch) {
  if (!atLeast(Isa::Avx512)) GTEST_SKIP() << "no AVX-512 at this level";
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

TEST(ForestSplit, TinyNodeBatchIsTheSequentialSearch) {
  if (!atLeast(Isa::Avx512)) GTEST_SKIP() << "no AVX-512 at this level";
  ta::Rng rng(29);
  for (int trial = 0; trial < 300; ++trial) {
    expectBatchIsSequential<16>(rng, trial);
    expectBatchIsSequential<32>(rng, trial);
  }
}

// The vectorised partition of a split node: the stable partition, and the class-draw bits every
// row and any row of each side has, for nodes of 1 to 100 rows (whole and partial registers).
TEST(ForestSplit, PartitionIsTheStablePartition) {
  if (!atLeast(Isa::Avx512)) GTEST_SKIP() << "no AVX-512 at this level";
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
          tableAt(Isa::Avx512)
              .partition(column.data(), bin, rows.data(), classDraws.data(), m, right.data(),
                         rightClassDraws.data());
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
// rows draw ~81) as presorted trees (core/forest/kernels/avx512vbmi2.cpp): the same trees as the
// general search.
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
