// The heating's pass over one group of kKickLanes particles (WhiteNoiseHeating::kick_block):
// the portable loop, and the same loop in AVX2 intrinsics, four particles a step, with the
// portable loop's operations so that it gives the same bits: a fused multiply-add wherever GCC
// contracts one there (a b + c d + e f is fma(e, f, fma(a, b, c d)), v + h f is fma(h, f, v)),
// and each lane's partials added in the same order. tests/unit/test_heating_group.cpp holds the
// two to the bit.
//
// Why by hand: the portable loop mixes float friction parts with double velocities, so GCC runs
// it at eight lanes, two registers a stream, and with the books spills nine registers a step
// to reload them: 59 loads and 32 stores per eight particles, where this form has 38 and 26.
// The pass waits on those, not on memory: alone it ran as slowly with 2000 particles, in L2,
// as with 32000. Where the build has AVX2 and FMA but not AVX-512 (kHeatingRunsAvx2Lanes),
// the AVX2 form runs and the portable loop does only a group's last count % 4 lanes: with the
// books the pass ran 15% faster, and a booked step 1% to 6% against the full model's (N =
// 32000, one thread). An AVX-512 build keeps the portable loop as it was timed there (GCC
// vectorises it with 32 registers); the AVX2 form is built and tested there too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "batched_rng.hpp"
#include "particles.hpp"
#include "simd_lanes.hpp"

namespace granular::md {

inline constexpr bool kHeatingRunsAvx2Lanes = GRANULAR_AVX2_KERNELS && !GRANULAR_AVX512_KERNELS;

// The form the heating's loop runs in, for a run's summary and `bench md`, beside
// vector_kernels_form: throughput depends on it.
inline const char* heating_loop_form() {
  return kHeatingRunsAvx2Lanes ? "AVX2, 4 lanes" : "compiler-vectorised";
}

// The streams that a heating pass reads and writes; the friction parts only with the books.
struct HeatingStreams {
  double* vx;
  double* vy;
  double* vz;
  const double* fx;
  const double* fy;
  const double* fz;
  float* ffx;
  float* ffy;
  float* ffz;
};

// One group's pass constants: the half-kick's h (0 without it) and the noise's amplitude per
// step of the centred word (WhiteNoiseHeating::amplitude_lsb_).
struct HeatingStep {
  double h;
  double amplitude_lsb;
};

// A pass's lane-wise partial sums (WhiteNoiseHeating::kick_block).
template <std::size_t kTotal>
using LanePartials = std::array<std::array<double, kKickLanes>, kTotal>;

// The portable loop over lanes [from, count) of the group of particles from `first`: the
// second half-kick v += h f (kHalfKick), the noise, the sums of v^2 before it and of v and v^2
// after, and with the books the friction's power before and after (Engine::book_friction_work)
// and its parts zeroed for the next force call.
template <bool kHalfKick, bool kBooks, std::size_t kTotal>
[[gnu::always_inline]] inline void kick_group(const HeatingStreams& s, std::size_t first,
                                              std::size_t from, std::size_t count,
                                              const KickLanes& kicks, HeatingStep step,
                                              LanePartials<kTotal>& partial) {
  // Raw restrict pointers: through the vectors' or the struct's members the loop does not
  // vectorise.
  double* __restrict const vx = s.vx;
  double* __restrict const vy = s.vy;
  double* __restrict const vz = s.vz;
  const double* __restrict const fx = s.fx;
  const double* __restrict const fy = s.fy;
  const double* __restrict const fz = s.fz;
  float* __restrict const ffx = s.ffx;
  float* __restrict const ffy = s.ffy;
  float* __restrict const ffz = s.ffz;
  const double h = step.h, amplitude = step.amplitude_lsb;
  [[maybe_unused]] const double half_h = 0.5 * h;
#pragma omp simd
  for (std::size_t l = from; l < count; ++l) {
    const std::size_t i = first + l;
    double ux = vx[i], uy = vy[i], uz = vz[i];
    if constexpr (kBooks)
      partial[5][l] += kick_power(ffx[i], ffy[i], ffz[i], ux, uy, uz, fx[i], fy[i], fz[i], half_h);
    if constexpr (kHalfKick) ux += h * fx[i], uy += h * fy[i], uz += h * fz[i];
    partial[0][l] += ux * ux + uy * uy + uz * uz;
    ux += amplitude * centred_steps32(kicks.word[0][l]);
    uy += amplitude * centred_steps32(kicks.word[1][l]);
    uz += amplitude * centred_steps32(kicks.word[2][l]);
    partial[1][l] += ux;
    partial[2][l] += uy;
    partial[3][l] += uz;
    partial[4][l] += ux * ux + uy * uy + uz * uz;
    if constexpr (kBooks) {
      partial[6][l] += kick_power(ffx[i], ffy[i], ffz[i], ux, uy, uz, fx[i], fy[i], fz[i], half_h);
      ffx[i] = 0.0f, ffy[i] = 0.0f, ffz[i] = 0.0f;  // read for the last time (Particles::ffx)
    }
    vx[i] = ux, vy[i] = uy, vz[i] = uz;
  }
}

#if GRANULAR_AVX2_KERNELS
namespace heating_avx2 {

struct Lanes3 {  // one 3-vector on four lanes
  __m256d x, y, z;
};

// a b + c d + e f as GCC contracts it in the portable loop (the header: why it must match).
inline __m256d dot3(__m256d a, __m256d b, __m256d c, __m256d d, __m256d e, __m256d f) {
  return _mm256_fmadd_pd(e, f, _mm256_fmadd_pd(a, b, _mm256_mul_pd(c, d)));
}

// kick_power on four lanes: ff.(u + half_h f).
inline __m256d kick_power(Lanes3 ff, __m256d ux, __m256d uy, __m256d uz, Lanes3 f, __m256d half_h) {
  return dot3(ff.x, _mm256_fmadd_pd(half_h, f.x, ux), ff.y, _mm256_fmadd_pd(half_h, f.y, uy), ff.z,
              _mm256_fmadd_pd(half_h, f.z, uz));
}

// partial[l..l+4) += x. Unaligned accesses, which cost nothing where the pass's partials are
// aligned (kick_block) and do not fault where a caller's are not.
inline void add_into(double* partial, __m256d x) {
  _mm256_storeu_pd(partial, _mm256_add_pd(_mm256_loadu_pd(partial), x));
}

// centred_steps32 (rng.hpp) on four words.
inline __m256d centred_steps(const std::uint32_t* words) {
  const __m128i w = _mm_load_si128(reinterpret_cast<const __m128i*>(words));
  return _mm256_cvtepi32_pd(_mm_xor_si128(w, _mm_set1_epi32(static_cast<int>(0x80000000u))));
}

}  // namespace heating_avx2

// kick_group over lanes [0, count) in steps of four; returns the lanes it did (count rounded
// down to four), for the portable loop to finish. The streams by value: through a reference
// GCC reloads every pointer after each store.
template <bool kHalfKick, bool kBooks, std::size_t kTotal>
[[gnu::always_inline]] inline std::size_t kick_group_avx2(const HeatingStreams s, std::size_t first,
                                                          std::size_t count, const KickLanes& kicks,
                                                          HeatingStep step,
                                                          LanePartials<kTotal>& partial) {
  using namespace heating_avx2;
  const __m256d h = _mm256_set1_pd(step.h), half_h = _mm256_set1_pd(0.5 * step.h);
  const __m256d amplitude = _mm256_set1_pd(step.amplitude_lsb);
  const std::size_t lanes = count / 4 * 4;
  for (std::size_t l = 0; l < lanes; l += 4) {
    const std::size_t i = first + l;
    __m256d ux = _mm256_loadu_pd(s.vx + i), uy = _mm256_loadu_pd(s.vy + i);
    __m256d uz = _mm256_loadu_pd(s.vz + i);
    const Lanes3 f = {_mm256_loadu_pd(s.fx + i), _mm256_loadu_pd(s.fy + i),
                      _mm256_loadu_pd(s.fz + i)};
    Lanes3 ff{};
    if constexpr (kBooks) {
      ff = {_mm256_cvtps_pd(_mm_loadu_ps(s.ffx + i)), _mm256_cvtps_pd(_mm_loadu_ps(s.ffy + i)),
            _mm256_cvtps_pd(_mm_loadu_ps(s.ffz + i))};
      add_into(&partial[5][l], kick_power(ff, ux, uy, uz, f, half_h));
    }
    if constexpr (kHalfKick) {
      ux = _mm256_fmadd_pd(h, f.x, ux);
      uy = _mm256_fmadd_pd(h, f.y, uy);
      uz = _mm256_fmadd_pd(h, f.z, uz);
    }
    add_into(&partial[0][l], dot3(ux, ux, uy, uy, uz, uz));
    ux = _mm256_fmadd_pd(amplitude, centred_steps(&kicks.word[0][l]), ux);
    uy = _mm256_fmadd_pd(amplitude, centred_steps(&kicks.word[1][l]), uy);
    uz = _mm256_fmadd_pd(amplitude, centred_steps(&kicks.word[2][l]), uz);
    add_into(&partial[1][l], ux);
    add_into(&partial[2][l], uy);
    add_into(&partial[3][l], uz);
    add_into(&partial[4][l], dot3(ux, ux, uy, uy, uz, uz));
    if constexpr (kBooks) {
      add_into(&partial[6][l], kick_power(ff, ux, uy, uz, f, half_h));
      _mm_storeu_ps(s.ffx + i, _mm_setzero_ps());
      _mm_storeu_ps(s.ffy + i, _mm_setzero_ps());
      _mm_storeu_ps(s.ffz + i, _mm_setzero_ps());
    }
    _mm256_storeu_pd(s.vx + i, ux);
    _mm256_storeu_pd(s.vy + i, uy);
    _mm256_storeu_pd(s.vz + i, uz);
  }
  return lanes;
}
#endif

// The group in the form this build runs (above: why).
template <bool kHalfKick, bool kBooks, std::size_t kTotal>
[[gnu::always_inline]] inline void kick_group_in_widest_form(const HeatingStreams& s,
                                                             std::size_t first, std::size_t count,
                                                             const KickLanes& kicks,
                                                             HeatingStep step,
                                                             LanePartials<kTotal>& partial) {
  std::size_t done = 0;
#if GRANULAR_AVX2_KERNELS
  if constexpr (kHeatingRunsAvx2Lanes)
    done = kick_group_avx2<kHalfKick, kBooks>(s, first, count, kicks, step, partial);
#endif
  kick_group<kHalfKick, kBooks>(s, first, done, count, kicks, step, partial);
}

}  // namespace granular::md
