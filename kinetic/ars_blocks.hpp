// Counter-based random blocks for the hot loops, the serial Monte Carlo streams (DSMC) and the
// MD kicks (batched_rng.hpp): ARS-4x32-7 (Salmon et al. 2011; Random123's ars.h), seven AES
// rounds of the counter under a Weyl-stepped key. With AES in hardware a 128-bit block costs
// about a quarter of a Philox4x32-10 block here (0.4 ns against 1.7 ns, four blocks per VAES
// instruction), and ARS is Crush-resistant from five rounds. A target without AES runs the same
// rounds in software (ars_software.hpp): the same bits on every build.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ars_software.hpp"

namespace granular {

// One block: AES-NI where the target has it, else ars4x32_7_software, the same bits.
Block128 ars4x32_7(const Block128& counter, const Block128& key);

inline constexpr std::size_t kBlocksPerCall = 32;

// Block b of a stream is ARS-4x32-7 of the counter (b low, b high, kind, 0) under the key
// (seed low, seed high, stream, 0); `out` receives kBlocksPerCall blocks from `first` on, four
// 32-bit words each, block after block.
struct BlockStream {
  std::uint32_t seed_low, seed_high, stream;
  Block128 key() const { return {seed_low, seed_high, stream, 0}; }
};
void random_blocks(const BlockStream& key, std::uint32_t kind, std::uint64_t first,
                   std::uint32_t* out);

// Which implementation this build runs: "ARS-4x32-7, VAES", "ARS-4x32-7, AES-NI" or
// "ARS-4x32-7, software AES" (the same bits).
const char* random_blocks_engine();

}  // namespace granular
