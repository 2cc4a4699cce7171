#include "ars_blocks.hpp"

#if defined(__AES__)
#include <Random123/ars.h>
#endif
#if defined(__AES__)
#include "ars_lanes.hpp"
#endif

namespace granular {

Block128 ars4x32_7(const Block128& counter, const Block128& key) {
#if defined(__AES__)
  const r123::ARS4x32::ctr_type c = {{counter[0], counter[1], counter[2], counter[3]}};
  const auto block = r123::ARS4x32{}(c, {{key[0], key[1], key[2], key[3]}});
  return {block.v[0], block.v[1], block.v[2], block.v[3]};
#else
  return ars4x32_7_software(counter, key);
#endif
}

#if defined(__VAES__) && defined(__AVX512F__)
void random_blocks(const BlockStream& key, std::uint32_t kind, std::uint64_t first,
                   std::uint32_t* out) {
  constexpr std::size_t kRegisters = kBlocksPerCall / 4;  // four counters per register
  const auto k = static_cast<long long>(kind);
  __m512i v[kRegisters];
  for (std::size_t r = 0; r < kRegisters; ++r) {
    const auto b = static_cast<long long>(first + 4 * r);
    v[r] = _mm512_set_epi64(k, b + 3, k, b + 2, k, b + 1, k, b);
  }
  ars4x32_7_vaes(v, key.key());
  for (std::size_t r = 0; r < kRegisters; ++r) _mm512_storeu_si512(out + 16 * r, v[r]);
}
const char* random_blocks_engine() {
  return "ARS-4x32-7, VAES";
}
#elif defined(__VAES__) && defined(__AVX2__)
void random_blocks(const BlockStream& key, std::uint32_t kind, std::uint64_t first,
                   std::uint32_t* out) {
  constexpr std::size_t kRegisters = 8;  // two counters per register, sixteen blocks a call
  const auto k = static_cast<long long>(kind);
  for (std::size_t b0 = 0; b0 < kBlocksPerCall; b0 += 2 * kRegisters) {
    __m256i v[kRegisters];
    for (std::size_t r = 0; r < kRegisters; ++r) {
      const auto b = static_cast<long long>(first + b0 + 2 * r);
      v[r] = _mm256_set_epi64x(k, b + 1, k, b);
    }
    ars4x32_7_vaes256(v, key.key());
    for (std::size_t r = 0; r < kRegisters; ++r)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * (b0 + 2 * r)), v[r]);
  }
}
const char* random_blocks_engine() {
  return "ARS-4x32-7, VAES (256-bit)";
}
#elif defined(__AES__)
void random_blocks(const BlockStream& key, std::uint32_t kind, std::uint64_t first,
                   std::uint32_t* out) {
  constexpr std::size_t kInFlight = 8;  // independent blocks per call of the rounds
  for (std::size_t b0 = 0; b0 < kBlocksPerCall; b0 += kInFlight) {
    __m128i v[kInFlight];
    for (std::size_t b = 0; b < kInFlight; ++b)
      v[b] = _mm_set_epi64x(static_cast<long long>(kind), static_cast<long long>(first + b0 + b));
    ars4x32_7_aesni(v, key.key());
    for (std::size_t b = 0; b < kInFlight; ++b)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 4 * (b0 + b)), v[b]);
  }
}
const char* random_blocks_engine() {
  return "ARS-4x32-7, AES-NI";
}
#else
void random_blocks(const BlockStream& key, std::uint32_t kind, std::uint64_t first,
                   std::uint32_t* out) {
  const Block128 k = key.key();
  for (std::size_t b = 0; b < kBlocksPerCall; ++b) {
    const std::uint64_t index = first + b;
    const Block128 block = ars4x32_7(
        {static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32), kind, 0}, k);
    for (int w = 0; w < 4; ++w) out[4 * b + w] = block[w];
  }
}
const char* random_blocks_engine() {
  return "ARS-4x32-7, software AES";
}
#endif

}  // namespace granular
