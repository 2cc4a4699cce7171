// Sums over particles whose result does not depend on the number of threads: partial sums over
// fixed blocks of indices, then a serial sum of the blocks in order. Floating-point addition is
// not associative, and a thread-dependent order would make runs with 1 and 2 threads diverge.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace granular::md {

inline constexpr std::size_t kReductionBlock = 4096;

// The blocks' partial sums added in block order: the step that makes a sum independent of
// which thread summed which block.
template <std::size_t K>
std::array<double, K> sum_in_block_order(const std::vector<std::array<double, K>>& partial) {
  std::array<double, K> total{};
  for (const auto& p : partial)
    for (std::size_t k = 0; k < K; ++k) total[k] += p[k];
  return total;
}

// f(begin, end, acc) adds the contributions of particles [begin, end) into acc[0..K), in order;
// the ranges are the fixed blocks, so a kernel may work on several particles at a time.
template <std::size_t K, class F>
std::array<double, K> deterministic_range_sum(std::size_t n, F&& f) {
  const std::size_t blocks = (n + kReductionBlock - 1) / kReductionBlock;
  std::vector<std::array<double, K>> partial(blocks);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < blocks; ++b) {
    std::array<double, K> acc{};
    f(b * kReductionBlock, std::min(n, (b + 1) * kReductionBlock), acc);
    partial[b] = acc;
  }
  return sum_in_block_order(partial);
}

// f(i, acc) adds particle i's contributions into acc[0..K).
template <std::size_t K, class F>
std::array<double, K> deterministic_sum(std::size_t n, F&& f) {
  return deterministic_range_sum<K>(
      n, [&](std::size_t begin, std::size_t end, std::array<double, K>& acc) {
        for (std::size_t i = begin; i < end; ++i) f(i, acc);
      });
}

}  // namespace granular::md
