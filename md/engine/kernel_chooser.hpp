// Chooses between two kernels that give the same bits by timing both on the run itself. Which
// is faster depends on the machine, N, the density and the thread count: measured here
// (interleaved runs, medians), the AVX-512 pair loop is 19% faster than the scalar one at
// N = 32000, phi = 0.10 or 0.40, one thread, but 12% slower at phi = 0.10 on two threads and 13%
// slower at N = 4000 (in cache, scalar loads beat gathers). So no fixed rule: trial blocks of
// kBlock consecutive calls alternate between the kernels, kTrials each, and the kernel with the
// smaller median block time then runs; every kRetune calls both are timed again (the system may
// cool, heat or compact). Blocks, not single calls: alternating call by call, each kernel ran on
// the caches the other left, and the chooser picked the slower one at phi = 0.10 on two threads.
// Results cannot depend on the choice; only the wall time does.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace granular::md {

template <class Kernel>
class KernelChooser {
 public:
  KernelChooser(Kernel a, Kernel b, bool b_available) : kernels_{a, b}, b_available_(b_available) {}

  Kernel next() const {
    if (!b_available_) return kernels_[0];
    const std::int64_t phase = calls_ % kRetune;
    return phase < 2 * kTrials * kBlock ? kernels_[(phase / kBlock) % 2] : kernels_[chosen_];
  }

  void record(double seconds) {
    const std::int64_t phase = calls_ % kRetune;
    ++calls_;
    if (!b_available_ || phase >= 2 * kTrials * kBlock) return;
    block_ += seconds;
    if (phase % kBlock != kBlock - 1) return;
    times_[(phase / kBlock) % 2].push_back(block_);
    block_ = 0;
    if (phase == 2 * kTrials * kBlock - 1) {
      chosen_ = median(times_[1]) < median(times_[0]) ? 1 : 0;
      for (auto& t : times_) t.clear();
    }
  }

  Kernel chosen() const { return kernels_[b_available_ ? chosen_ : 0]; }

  static constexpr std::int64_t kBlock = 16;     // consecutive calls of one kernel per trial block
  static constexpr std::int64_t kTrials = 3;     // blocks per kernel
  static constexpr std::int64_t kRetune = 4000;  // calls between two tunings

 private:
  static double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }

  std::array<Kernel, 2> kernels_;
  bool b_available_;
  std::int64_t calls_ = 0;
  std::size_t chosen_ = 0;
  double block_ = 0;
  std::array<std::vector<double>, 2> times_;
};

}  // namespace granular::md
