// The presorted trees' kernels (core/forest/kernels/avx512vbmi2.cpp) against the sorted keys:
// the tree's column orders, a node's class counts and children, and the scores of its tiny,
// segmented and wide nodes.
#include "tests/forest_kernel_cases.hpp"

namespace {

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
           int(rng.below(uint32_t(ta::detail::kPresortedForestRows - (Words == 1 ? 0 : 65))));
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
  const size_t stride = ta::detail::kPresortedForestRows;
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
  const ta::detail::LocalRows all = tableAt(Isa::Avx512Vbmi2)
                                        .presortTree(data, t.drawn.data(), uint32_t(t.drawn.size()),
                                                     t.cls.data(), classes, t.draws.data(), t.tree);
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
  const size_t stride = ta::detail::kPresortedForestRows;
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
  const ta::detail::KernelTable& vbmi2 = tableAt(Isa::Avx512Vbmi2);
  const ta::detail::LaneKernels& kernels = *vbmi2.forLanes(L);
  constexpr bool wide = Words == 2;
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
    vbmi2.splitNodeRows(t.data.codes.data() + size_t(f * t.rows), tree, bin, member, &left, &right);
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
  const ta::detail::PresortedNode n = kernels.presortedCounts(wide)(tree, member, nodeCount.data());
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
  // Registers a candidate: the fewest that hold the node, but 1 in 4 of 33-48 rows take four.
  const int registers = m > 32 && trial % 4 == 0 ? 4 : tinyNodeRegisters(m);
  kernels.presortedTinyNode(wide, registers, 1)(order, orderCodes, member, tree, m, counts.classes,
                                                start, &first);
  kernels.presortedTinyNode(wide, registers, batched)(order, orderCodes, member, tree, m,
                                                      counts.classes, start, batch);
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
  tableAt(Isa::Avx512Vbmi2)
      .forLanes(L)
      ->presortedSegments(Words == 2, S, G)(order, orderCodes, candidates, t.node, t.tree, m,
                                            counts.classes, start, &scores);
  expectSegmentsResolveAsTheSequentialSearch<S>(scores, columns, classes, start, trial);
}

// For a random node of 65 to 127 rows of a wide presorted tree, scorePresortedWideNodeAvx512
// gives what the sorted keys give: a node's first candidate, then the others against the best so
// far, one a call. The kernel is the smallest that fits the node (or, every other trial, the one
// of 127 rows).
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
    const ta::detail::LaneKernels& kernels = *tableAt(Isa::Avx512Vbmi2).forLanes(L);
    const ta::detail::PresortedWideNodeFn score =
        trial % 2 == 0 ? kernels.presortedWideNodes[2] : kernels.presortedWideNode(uint32_t(m));
    score(t.order(f), t.orderCodes(f), t.node, t.tree, m, counts.classes, floorGot, &scores);
    Record got{-1, -1, floorGot};
    takeLanes(scores, 0, ta::detail::kWideNodeLanes, 0, got);
    ASSERT_EQ(got.bin, want.bin) << "trial " << trial << " candidate " << k << ", " << m << " rows";
    ASSERT_EQ(got.score, want.score) << "trial " << trial << " candidate " << k;
    floorWanted = want.score;
    floorGot = got.score;
  }
}

TEST(ForestSplit, PresortedTreesScoreAsTheSortedKeys) {
  if (!atLeast(Isa::Avx512Vbmi2)) GTEST_SKIP() << "no AVX-512 VBMI2 and BITALG at this level";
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

}  // namespace
