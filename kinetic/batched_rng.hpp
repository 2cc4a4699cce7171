// Random numbers for the hot loops. The MD kicks: ARS-4x32-7 (ars_blocks.hpp), 32 counters at a
// time, four per VAES instruction where the build targets AVX-512 and VAES, one block at a time
// otherwise. The bits are the same on every path (tests/unit/test_batched_rng.cpp checks them),
// so the MD kicks made here are the kicks of rng.hpp's kick_block, bit for bit. The serial DSMC
// stream (BatchedRng) draws on the same ARS blocks.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "ars_blocks.hpp"
#include "rng.hpp"

namespace granular {

inline constexpr std::size_t kKickLanes = 32;  // a multiple of 8

// The kick uniforms of kKickLanes particles in structure-of-arrays form: word[k][l] is uniform k
// (axis x, y, z) of lane l.
struct KickLanes {
  alignas(64) std::array<std::array<std::uint32_t, kKickLanes>, 3> word;
};

// The MD white-noise kick uniforms (kick_block's first three words) of kKickLanes particles at
// one step: out.word[k][l] for particle tags[l], k = 0, 1, 2.
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, KickLanes& out);

// A sequential stream of uniforms, 64-bit words, standard normals and points in the unit disc
// for serial Monte Carlo (DSMC), refilled in blocks from ars_blocks.hpp. Each refill is a pure
// function of (seed, stream, refill index, kind), so a run is reproducible. Words and disc points
// are identical on every path; normals to single-precision rounding (glibc's vector logf and
// Newton-refined estimates on AVX-512, its 8-lane logf with division and square root on AVX2,
// std::log, division and square root otherwise).
class BatchedRng {
 public:
  static constexpr std::size_t kWords = 512;                     // 64-bit words per refill
  static constexpr std::size_t kTries = 2 * 2 * kBlocksPerCall;  // disc tries per refill

  BatchedRng(std::uint64_t seed, Stream stream);

  std::uint64_t bits() {
    if (next_word_ == kWords) refill_words();
    return words_[next_word_++];
  }
  double uniform() { return to_unit(bits()); }  // [0, 1), 53 bits
  // n words into out: the same as n calls of bits().
  void words(std::uint64_t* out, std::size_t n) {
    while (n > 0) {
      if (next_word_ == kWords) refill_words();
      const std::size_t take = std::min(n, kWords - next_word_);
      std::copy_n(&words_[next_word_], take, out);
      next_word_ += take, out += take, n -= take;
    }
  }
  // Marsaglia's polar method from a point (x, y) of the unit disc, both outputs used:
  // z = (x, y) sqrt(-2 ln s / s), s = x^2 + y^2, in single precision (relative error below
  // 1e-6, far under any statistic drawn from them; the polar transform in double precision cost
  // twice as much, the larger part of a DSMC collision). The coordinates have 32 random bits, so
  // s reaches 2^-62 and |z| reaches 9.3: the tails are those of the normal law.
  double normal() {
    if (next_normal_ == normals_end_) refill_normals();
    return normals_[next_normal_++];
  }
  // n normals into out: the same values as n calls of normal(). Whole refills go straight into
  // out while it has room for one.
  void normals(double* out, std::size_t n) {
    while (n > 0) {
      if (next_normal_ == normals_end_ && n >= kMaxNormalsPerRefill) {
        const std::size_t made = polar_normals(out);
        out += made, n -= made;
        continue;
      }
      if (next_normal_ == normals_end_) refill_normals();
      const std::size_t take = std::min(n, normals_end_ - next_normal_);
      std::copy_n(&normals_[next_normal_], take, out);
      next_normal_ += take, out += take, n -= take;
    }
  }
  // n disc points into x, y, s, root: the same as n calls of disc().
  void discs(double* x, double* y, double* s, double* root, std::size_t n) {
    while (n > 0) {
      if (next_disc_ == discs_end_) refill_discs();
      const std::size_t take = std::min(n, discs_end_ - next_disc_);
      std::copy_n(&disc_x_[next_disc_], take, x);
      std::copy_n(&disc_y_[next_disc_], take, y);
      std::copy_n(&disc_s_[next_disc_], take, s);
      std::copy_n(&disc_root_[next_disc_], take, root);
      next_disc_ += take, x += take, y += take, s += take, root += take, n -= take;
    }
  }
  // k <= 8 consecutive disc points, as k calls of disc() would give them: pointers to their x,
  // y, s and root, each readable for eight entries. In place where the buffer holds them, else
  // through `scratch` (four arrays of eight).
  struct DiscRun {
    const double *x, *y, *s, *root;
  };
  DiscRun disc_run(std::size_t k, double (&scratch)[4][8]) {
    if (discs_end_ - next_disc_ >= k) {
      const DiscRun run = {&disc_x_[next_disc_], &disc_y_[next_disc_], &disc_s_[next_disc_],
                           &disc_root_[next_disc_]};
      next_disc_ += k;
      return run;
    }
    discs(scratch[0], scratch[1], scratch[2], scratch[3], k);
    return {scratch[0], scratch[1], scratch[2], scratch[3]};
  }
  // A point uniform in the unit disc: coordinates in single precision (the normals' tries; 24
  // bits resolve a collision normal's direction far below any statistic), the squared radius
  // s = x^2 + y^2 (0 < s <= 1) and root = 2 sqrt(1 - s) in double precision, so that Marsaglia's
  // point on the sphere (root x, root y, 1 - 2 s) has unit length to double rounding.
  struct DiscPoint {
    double x, y, s, root;
  };
  DiscPoint disc() {
    if (next_disc_ == discs_end_) refill_discs();
    const std::size_t k = next_disc_++;
    return {disc_x_[k], disc_y_[k], disc_s_[k], disc_root_[k]};
  }

 private:
  void refill_words();
  void refill_normals();
  // One refill's normals into out (room for kMaxNormalsPerRefill); returns how many.
  std::size_t polar_normals(double* out);
  static constexpr std::size_t kMaxNormalsPerRefill = 2 * kTries;
  void refill_discs();

  BlockStream key_;
  std::uint64_t word_refills_ = 0, normal_refills_ = 0, disc_refills_ = 0;
  std::size_t next_word_ = kWords, next_normal_ = 0, normals_end_ = 0;
  std::size_t next_disc_ = 0, discs_end_ = 0;
  alignas(64) std::array<std::uint64_t, kWords> words_{};
  alignas(64) std::array<double, kMaxNormalsPerRefill> normals_{};
  // Eight entries readable beyond the last point.
  alignas(64) std::array<double, kTries + 8> disc_x_{}, disc_y_{}, disc_s_{}, disc_root_{};
};

}  // namespace granular
