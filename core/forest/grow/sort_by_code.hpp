#pragma once
// A node's rows sorted by their code in one candidate column, for the sweeps over sorted keys
// (more than 32 classes, and the general weighted search).
#include <cstdint>

namespace ta::detail {

// keys[0..m) = code << (bits of Key - 8) | payload[q], ascending by code; stable but for the
// smallest nodes (insertion sort on the whole key), which the sweeps do not depend on.
template <typename Key>
void sortByCode(const uint8_t* col, const uint32_t* idx, const Key* payload, uint32_t m, int bins,
                Key* keys, Key* tmp) {
  constexpr int s = int(sizeof(Key)) * 8 - 8;
  if (m <= 16) {
    for (uint32_t q = 0; q < m; ++q) {
      const Key v = (Key(col[idx[q]]) << s) | payload[q];
      uint32_t r = q;
      while (r > 0 && keys[r - 1] > v) {
        keys[r] = keys[r - 1];
        --r;
      }
      keys[r] = v;
    }
  } else if (bins <= 32 || m >= 64) {
    // Counting sort over the column's bins: O(m + bins).
    uint32_t start[257] = {0};
    for (uint32_t q = 0; q < m; ++q)
      ++start[col[idx[q]] + 1];
    for (int b = 0; b < bins; ++b)
      start[b + 1] += start[b];
    for (uint32_t q = 0; q < m; ++q) {
      const uint32_t code = col[idx[q]];
      keys[start[code]++] = (Key(code) << s) | payload[q];
    }
  } else {
    // Mid-size node, many bins: two stable passes on 4-bit digits of the code, O(m + 16).
    uint32_t lo[17] = {0}, hi[17] = {0};
    for (uint32_t q = 0; q < m; ++q) {
      const uint32_t code = col[idx[q]];
      ++lo[(code & 15) + 1];
      ++hi[(code >> 4) + 1];
    }
    for (int b = 0; b < 16; ++b) {
      lo[b + 1] += lo[b];
      hi[b + 1] += hi[b];
    }
    for (uint32_t q = 0; q < m; ++q) {
      const uint32_t code = col[idx[q]];
      tmp[lo[code & 15]++] = (Key(code) << s) | payload[q];
    }
    for (uint32_t q = 0; q < m; ++q) {
      const Key key = tmp[q];
      keys[hi[key >> (s + 4)]++] = key;
    }
  }
}

}  // namespace ta::detail
