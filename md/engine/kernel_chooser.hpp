// Chooses between two kernels that give the same bits by timing both on the run itself. Which
// is faster depends on the machine, N and the density: measured here (interleaved runs, medians),
// the AVX-512 pair loop is 19% faster than the scalar one at N = 32000 and phi = 0.10 or 0.40,
// 13% slower at N = 4000, phi = 0.10 (all in cache, where scalar loads are cheaper than gathers),
// and even at N = 350000. So no fixed rule: the first 2 kTrials calls alternate, the kernel with
// the smaller median time then runs, and every kRetune calls both are timed again (the system may
// cool, heat or compact). Results cannot depend on the choice; only the wall time does.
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
    return phase < 2 * kTrials ? kernels_[phase % 2] : kernels_[chosen_];
  }

  void record(double seconds) {
    const std::int64_t phase = calls_ % kRetune;
    ++calls_;
    if (!b_available_ || phase >= 2 * kTrials) return;
    times_[phase % 2].push_back(seconds);
    if (phase == 2 * kTrials - 1) {
      chosen_ = median(times_[1]) < median(times_[0]) ? 1 : 0;
      for (auto& t : times_) t.clear();
    }
  }

  Kernel chosen() const { return kernels_[b_available_ ? chosen_ : 0]; }

 private:
  static constexpr std::int64_t kTrials = 5;
  static constexpr std::int64_t kRetune = 2000;

  static double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }

  std::array<Kernel, 2> kernels_;
  bool b_available_;
  std::int64_t calls_ = 0;
  std::size_t chosen_ = 0;
  std::array<std::vector<double>, 2> times_;
};

}  // namespace granular::md
