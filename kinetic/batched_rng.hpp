// Random numbers for the hot loops, made 32 counters at a time: Philox4x32-10 on AVX-512 lanes
// where the build targets it, Random123's scalar Philox4x32 otherwise. The bits are the same on
// both paths (tests/unit/test_batched_rng.cpp checks them against Random123), so the MD kicks
// made here are the kicks of rng.hpp's kick_block, bit for bit, at about a fifth of the cost.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rng.hpp"

namespace granular {

inline constexpr std::size_t kPhiloxLanes = 32;  // a multiple of 8

// Philox4x32-10 counters in structure-of-arrays form: word[k][l] is word k of lane l's counter
// on input and of its random block on output.
struct PhiloxLanes {
  alignas(64) std::array<std::array<std::uint32_t, kPhiloxLanes>, 4> word;
};

// Replaces the kPhiloxLanes counters by their Philox4x32-10 blocks under the key (key0, key1).
void philox_lanes(std::uint32_t key0, std::uint32_t key1, PhiloxLanes& lanes);

// The MD white-noise kick uniforms (kick_block's first three words) of kPhiloxLanes particles at
// one step: out.word[k][l] for particle tags[l], k = 0, 1, 2.
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, PhiloxLanes& out);

// A sequential stream of uniforms, 64-bit words and standard normals for serial Monte Carlo
// (DSMC), refilled in blocks. Each block is a pure function of (seed, stream, block index, kind),
// so a run is reproducible; words are identical on every path, normals to rounding (Box-Muller
// through glibc's vector log/sin/cos on AVX-512, through std::log/cos/sin otherwise).
class BatchedRng {
 public:
  static constexpr std::size_t kBlock = 512;  // values made per refill

  BatchedRng(std::uint64_t seed, Stream stream);

  std::uint64_t bits() {
    if (next_word_ == kBlock) refill_words();
    return words_[next_word_++];
  }
  double uniform() { return to_unit(bits()); }  // [0, 1), 53 bits
  // Box-Muller from two 53-bit uniforms: exact in distribution to within rounding, tails
  // included (|z| reaches 8.6).
  double normal() {
    if (next_normal_ == kBlock) refill_normals();
    return normals_[next_normal_++];
  }

 private:
  void refill_words();
  void refill_normals();

  std::uint32_t key0_, key1_, stream_;
  std::uint64_t word_blocks_ = 0, normal_blocks_ = 0;
  std::size_t next_word_ = kBlock, next_normal_ = kBlock;
  alignas(64) std::array<std::uint64_t, kBlock> words_{};
  alignas(64) std::array<double, kBlock> normals_{};
};

}  // namespace granular
