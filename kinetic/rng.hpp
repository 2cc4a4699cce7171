// Counter-based random numbers (Philox4x64-10; the MD kicks ARS-4x32-7). A draw is a pure function
// of (seed, stream, counter words), so results do not depend on thread count, loop order or
// restarts. Every stream id of the project is listed here, once.
#pragma once

#include <cstdint>

#include <Random123/philox.h>

#include "ars_blocks.hpp"

namespace granular {

enum class Stream : std::uint64_t {
  kLatticeVacancies = 1,
  kInitialVelocities = 2,
  kWhiteNoise = 3,
  kDsmcCollisions = 10,
  kDsmcNoise = 11,
  kDsmcVdfDraws = 12,  // the VDF's draws of pending noise, apart so that the run does not see them
  kSdeNoise = 20,
};

using Philox = r123::Philox4x64;

// Maps 64 random bits to a double uniform in [0, 1), 53 bits of mantissa.
inline double to_unit(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

// The MD kicks: ARS-4x32-7 (ars_blocks.hpp) keyed by (seed low/high words, stream, 0) with counter
// (step low/high, tag low/high). A kick needs three uniforms, and 32 bits each resolve u - 1/2 far
// below anything physical. The layout, in one place: kick_block and the batched kick_lanes
// (batched_rng.hpp) both use it.
inline Block128 kick_key(std::uint64_t seed) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
          static_cast<std::uint32_t>(Stream::kWhiteNoise), 0};
}
inline Block128 kick_counter(std::uint64_t step, std::uint64_t tag) {
  return {static_cast<std::uint32_t>(step), static_cast<std::uint32_t>(step >> 32),
          static_cast<std::uint32_t>(tag), static_cast<std::uint32_t>(tag >> 32)};
}
// One particle's kick block (the scalar reference of kick_lanes).
inline Block128 kick_block(std::uint64_t seed, std::uint64_t step, std::uint64_t tag) {
  return ars4x32_7(kick_counter(step, tag), kick_key(seed));
}
// Maps 32 random bits to a double uniform in [0, 1).
inline double to_unit32(std::uint32_t bits) {
  return static_cast<double>(bits) * 0x1.0p-32;
}
// to_unit32(bits) - 0.5 exactly, uniform in [-1/2, 1/2): (bits - 2^31) 2^-32 is a multiple of
// 2^-32 below 1 in magnitude, exact in a double either way. The signed conversion vectorises to
// one instruction where GCC 12 gives the unsigned one three (a signed conversion, a compare and
// a masked add of 2^32): the white-noise pass ran 4% to 8% faster (N = 32000, one thread).
// centred_steps32 is the same before its scaling, bits - 2^31, for a caller that folds the
// exact 2^-32 into its own factor (WhiteNoiseHeating::amplitude_lsb_).
inline double centred_steps32(std::uint32_t bits) {
  return static_cast<double>(static_cast<std::int32_t>(bits ^ 0x80000000u));
}
inline double centred_unit32(std::uint32_t bits) {
  return centred_steps32(bits) * 0x1.0p-32;
}

// A sequential generator on top of Philox, for serial algorithms (placement, DSMC, SDE walkers):
// each instance is one (seed, stream, lane) and walks its counter.
class SequentialRng {
 public:
  SequentialRng(std::uint64_t seed, Stream stream, std::uint64_t lane = 0)
      : key_{{seed, static_cast<std::uint64_t>(stream)}}, counter_{{0, lane, 0, 0}} {}

  double uniform() {
    if (next_ == 4) refill();
    return to_unit(block_.v[next_++]);
  }
  std::uint64_t bits() {
    if (next_ == 4) refill();
    return block_.v[next_++];
  }
  // Uniform integer in [0, n), by Lemire's multiply-shift (bias < n / 2^64, negligible here).
  std::uint64_t below(std::uint64_t n) {
    __extension__ using u128 = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<u128>(bits()) * n) >> 64);
  }
  // Standard normal (Marsaglia's polar method), both outputs of a pair used.
  double normal();

  std::uint64_t position() const { return counter_.v[0] * 4 + next_; }

 private:
  void refill() {
    block_ = Philox{}(counter_, key_);
    ++counter_.v[0];
    next_ = 0;
  }
  Philox::key_type key_;
  Philox::ctr_type counter_;
  Philox::ctr_type block_{};
  int next_ = 4;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace granular
