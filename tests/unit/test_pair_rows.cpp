// The AVX-512 pair kernel against the scalar loop it replaces: bitwise equal forces, since each
// lane does the scalar loop's operations in the scalar loop's order (pair_rows_avx512.hpp).
#include <gtest/gtest.h>

#include "md_fixtures.hpp"
#include "pair_forces.hpp"

using namespace granular;

#if GRANULAR_AVX512_PAIR_ROWS
namespace {

// Returns whether the kernels saw a pair inside the core.
template <class Law>
bool expect_bitwise_equal_forces(md::Particles p, const md::Box& box, const Law& law) {
  const md::ShellPotential shell = md::Physics{}.shell;
  md::NeighborList list(shell.R2, 0.15);
  list.rebuild(p, box);
  if constexpr (Law::kUsesVelocity) p.enable_friction_forces();
  md::Particles q = p;
  const md::PairArrays a = md::PairArrays::of<Law>(p), b = md::PairArrays::of<Law>(q);
  bool overlap_scalar = false, overlap_vector = false;
  for (std::size_t begin = 0; begin < p.size(); begin += md::kPairRowGroup) {
    const std::size_t end = std::min(p.size(), begin + md::kPairRowGroup);
    overlap_scalar |= md::pair_rows_scalar(a, list, box, shell, law, begin, end);
    overlap_vector |= md::pair_rows_avx512(b, list, box, shell, law, begin, end);
  }
  EXPECT_EQ(overlap_scalar, overlap_vector);
  int differing = 0, interacting = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    differing += p.fx[i] != q.fx[i] || p.fy[i] != q.fy[i] || p.fz[i] != q.fz[i];
    if (Law::kUsesVelocity)
      differing += p.ffx[i] != q.ffx[i] || p.ffy[i] != q.ffy[i] || p.ffz[i] != q.ffz[i];
    interacting += p.fx[i] != 0.0;
    if (differing == 1 && (p.fx[i] != q.fx[i] || p.fy[i] != q.fy[i]))
      ADD_FAILURE() << "first difference at row " << i << ": " << p.fx[i] << " vs " << q.fx[i];
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(interacting, static_cast<int>(p.size() / 4)) << "too few pairs to test anything";
  return overlap_vector;
}

}  // namespace

TEST(PairRows, Avx512KernelIsBitwiseTheScalarLoop) {
  for (std::uint64_t seed : {1, 2}) {
    const md::Box box(11.0);  // rows of all lengths; 8-row groups with a ragged last group
    const md::Particles p = fixtures::random_gas(803, box, 1.005, 1.0, seed);
    EXPECT_FALSE(expect_bitwise_equal_forces(p, box, md::Frictionless{}));
    EXPECT_FALSE(expect_bitwise_equal_forces(p, box, md::SolidFriction{0.3, 0.0005}));
  }
}

TEST(PairRows, Avx512KernelFlagsTheCoreLikeTheScalarLoop) {
  const md::Box box(11.0);
  md::Particles p = fixtures::random_gas(803, box, 1.005, 1.0, 3);
  p.x[17] = p.x[5] + 0.9, p.y[17] = p.y[5], p.z[17] = p.z[5];  // r = 0.9 < R1
  box.wrap(p.x[17]);
  EXPECT_TRUE(expect_bitwise_equal_forces(p, box, md::Frictionless{}));
  EXPECT_TRUE(expect_bitwise_equal_forces(p, box, md::SolidFriction{0.3, 0.0005}));
}
#else
TEST(PairRows, Avx512KernelIsBitwiseTheScalarLoop) {
  GTEST_SKIP() << "built without AVX-512: the scalar loop is the kernel";
}
#endif
