// The neighbour list against the obvious O(N^2) definition: row i holds every j > i within
// R2 + skin (minimum image), once, in ascending cell order (a half list); for both candidate scans
// (particles stored in cell order after a rebuild, and the gathered order of build_in_place).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "initial_state.hpp"
#include "md_fixtures.hpp"
#include "neighbor_list.hpp"

#include <omp.h>

using namespace granular;

namespace {

void expect_rows_are_exactly_the_pairs_in_range(const md::Particles& p, const md::Box& box,
                                                const md::NeighborList& list) {
  const double range2 = list.list_range() * list.list_range();
  std::size_t stored = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::set<std::int32_t> expected;
    for (std::size_t j = 0; j < p.size(); ++j) {
      const double dx = box.minimum_image(p.x[i] - p.x[j]);
      const double dy = box.minimum_image(p.y[i] - p.y[j]);
      const double dz = box.minimum_image(p.z[i] - p.z[j]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      // A pair within rounding of the range may go either way (range_scan.hpp).
      if (j > i && std::abs(r2 - range2) > 1e-12 * range2 && r2 < range2)
        expected.insert(static_cast<std::int32_t>(j));
    }
    const std::int32_t* row = list.neighbors(i);
    const std::set<std::int32_t> got(row, row + list.count(i));
    EXPECT_EQ(got.size(), static_cast<std::size_t>(list.count(i))) << "duplicate in row " << i;
    for (std::int32_t j : expected) EXPECT_TRUE(got.count(j)) << "row " << i << " lacks " << j;
    for (std::int32_t j : got) {
      EXPECT_GT(j, static_cast<std::int32_t>(i)) << "each pair belongs to its lower index's row";
      const double dx = box.minimum_image(p.x[i] - p.x[j]);
      const double dy = box.minimum_image(p.y[i] - p.y[j]);
      const double dz = box.minimum_image(p.z[i] - p.z[j]);
      EXPECT_LT(dx * dx + dy * dy + dz * dz, range2 * (1 + 1e-12)) << "row " << i << ": " << j;
    }
    stored += got.size();
  }
  EXPECT_GT(stored, p.size() / 2) << "too few pairs to test anything";
}

}  // namespace

TEST(NeighborList, RowsAfterARebuildAreExactlyThePairsInRange) {
  for (double L : {7.6, 9.0, 12.5}) {  // 6, 7 and 10 cells per side (with range 1.25)
    const md::Box box(L);
    md::Particles p =
        fixtures::random_gas(static_cast<std::size_t>(0.5 * L * L * L), box, 1.01, 1.0, 11);
    md::NeighborList list(1.1, 0.15);
    list.rebuild(p, box);
    expect_rows_are_exactly_the_pairs_in_range(p, box, list);
  }
}

TEST(NeighborList, RowsInUnsortedOrderAreExactlyThePairsInRange) {
  const md::Box box(9.0);
  const md::Particles p = fixtures::random_gas(360, box, 1.01, 1.0, 12);  // insertion order
  md::NeighborList list(1.1, 0.15);
  list.build_in_place(p, box);
  expect_rows_are_exactly_the_pairs_in_range(p, box, list);
}

TEST(NeighborList, SmallBoxUsesOneCellAndStillFindsEveryPair) {
  const md::Box box(3.2);  // fewer than three cells of width 1.25 per side
  md::Particles p = fixtures::random_gas(12, box, 1.01, 1.0, 13);
  md::NeighborList list(1.1, 0.15);
  list.rebuild(p, box);
  const double range2 = list.list_range() * list.list_range();
  std::size_t expected = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      const double dx = box.minimum_image(p.x[i] - p.x[j]);
      const double dy = box.minimum_image(p.y[i] - p.y[j]);
      const double dz = box.minimum_image(p.z[i] - p.z[j]);
      expected += j > i && dx * dx + dy * dy + dz * dz < range2;
    }
  std::size_t stored = 0;
  for (std::size_t i = 0; i < p.size(); ++i) stored += static_cast<std::size_t>(list.count(i));
  EXPECT_EQ(stored, expected);
  EXPECT_GT(expected, 0u);
}

// A fill sizes each thread's region from the last build; when the gas has grown much denser
// since (here: the same particles squeezed into an eighth of the box), the blocks outgrow their
// regions and continue in buffers of their own, and the list grows to hold them. The rows must
// still be exact, at one thread, two and three.
TEST(NeighborList, RowsStayExactWhenTheListOutgrowsItsRoom) {
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    const md::Box box(18.0);
    md::Particles p = fixtures::random_gas(3000, box, 1.01, 1.0, 5);
    md::NeighborList list(1.1, 0.15);
    list.rebuild(p, box);
    for (std::size_t i = 0; i < p.size(); ++i) p.x[i] *= 0.5, p.y[i] *= 0.5, p.z[i] *= 0.5;
    list.rebuild(p, box);
    expect_rows_are_exactly_the_pairs_in_range(p, box, list);
    list.rebuild(p, box);  // and again from the grown sizes, in place
    expect_rows_are_exactly_the_pairs_in_range(p, box, list);
  }
  omp_set_num_threads(omp_get_num_procs());
}

// Threads whose blocks (rows in z order: the lower and the upper half) change places in density
// between builds: first the lower half spread over three quarters of the box and the upper half
// squeezed into the last quarter, then the other way round. At the second build the lower
// blocks outgrow their room (sized from the last build) threefold and continue in their tails,
// while the total still fits the allocation: the upper blocks must move up past their regions,
// the highest first, before the tails land below them. The rows must be exact, and in the order
// of a list built at one thread, entry for entry (the forces' bits follow that order).
TEST(NeighborList, BlocksThatOutgrowTheirRoomMoveTheBlocksAfterThem) {
  for (const int threads : {2, 3, 4}) {
    omp_set_num_threads(threads);
    const double L = 18.0;
    const md::Box box(L);
    md::Particles p = fixtures::random_gas(3000, box, 1.01, 1.0, 8);
    md::NeighborList list(1.1, 0.15);
    list.rebuild(p, box);
    for (double& z : p.z) z = z < 0.5 * L ? 1.5 * z : 0.75 * L + 0.5 * (z - 0.5 * L);
    list.rebuild(p, box);
    for (double& z : p.z) z = z < 0.75 * L ? z / 3.0 : 0.25 * L + 3.0 * (z - 0.75 * L);
    list.rebuild(p, box);
    expect_rows_are_exactly_the_pairs_in_range(p, box, list);
    omp_set_num_threads(1);
    md::Particles same = p;
    md::NeighborList serial(1.1, 0.15);
    serial.rebuild(same, box);
    ASSERT_EQ(list.size(), serial.size()) << threads << " threads";
    ASSERT_EQ(list.rows(), serial.rows());
    for (std::size_t i = 0; i <= p.size(); ++i)
      ASSERT_EQ(list.offsets()[i], serial.offsets()[i]) << "row " << i << ", " << threads;
    for (std::size_t e = 0; e < list.size(); ++e)
      ASSERT_EQ(list.entries()[e], serial.entries()[e]) << "entry " << e << ", " << threads;
  }
  omp_set_num_threads(omp_get_num_procs());
}

// Once a block has outgrown its room, the rest of its rows go to its tail, even a row short
// enough to fit what is left of the room (a row's room is its candidates', which vary from cell
// to cell): twenty jittered lattices squeezed in z by 6% to 25% between two builds, each list at
// two threads entry for entry the list of one.
TEST(NeighborList, RowsAfterABlockOutgrewItsRoomAllGoToItsTail) {
  const md::Box box(34.0);  // 20000 particles: the regions' fixed 1024 to spare is 3% of one
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    omp_set_num_threads(2);
    md::Particles p = md::fcc_lattice(20000, box, seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.4, 0.4);
    for (auto* a : {&p.x, &p.y, &p.z})
      for (double& c : *a) c = std::clamp(c + jitter(rng), 0.0, std::nextafter(box.L, 0.0));
    md::NeighborList list(1.1, 0.15);
    list.rebuild(p, box);
    const double squeeze = 0.75 + 0.01 * static_cast<double>(seed - 1);
    for (double& z : p.z) z *= squeeze;
    list.rebuild(p, box);
    omp_set_num_threads(1);
    md::Particles same = p;
    md::NeighborList serial(1.1, 0.15);
    serial.rebuild(same, box);
    ASSERT_EQ(list.size(), serial.size()) << "seed " << seed;
    for (std::size_t e = 0; e < list.size(); ++e)
      ASSERT_EQ(list.entries()[e], serial.entries()[e]) << "entry " << e << ", seed " << seed;
  }
  omp_set_num_threads(omp_get_num_procs());
}

// A rebuild sorts the particles by cell, carrying each one's position, velocity, images and tag
// to its new slot, and returns the forces and friction parts zero (their memory was the sort's
// scratch; every caller computes them anew).
TEST(NeighborList, ARebuildCarriesTheStateAndZeroesTheForces) {
  const md::Box box(12.5);
  md::Particles p = fixtures::random_gas(900, box, 1.01, 1.0, 4);
  p.enable_friction_forces();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.fx[i] = 1.0 + i, p.fy[i] = 2.0 + i, p.fz[i] = 3.0 + i;
    p.ffx[i] = p.ffy[i] = p.ffz[i] = 0.5f;
    p.ix[i] = static_cast<std::int32_t>(i % 5) - 2, p.iy[i] = 7,
    p.iz[i] = -static_cast<std::int32_t>(i);
  }
  const md::Particles before = p;
  md::NeighborList list(1.1, 0.15);
  list.rebuild(p, box);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto i = static_cast<std::size_t>(p.tag[k]);  // fixtures tag particle i as i
    ASSERT_LT(i, before.size());
    moved += i != k;
    EXPECT_EQ(p.x[k], before.x[i]);
    EXPECT_EQ(p.y[k], before.y[i]);
    EXPECT_EQ(p.z[k], before.z[i]);
    EXPECT_EQ(p.vx[k], before.vx[i]);
    EXPECT_EQ(p.vy[k], before.vy[i]);
    EXPECT_EQ(p.vz[k], before.vz[i]);
    EXPECT_EQ(p.ix[k], before.ix[i]);
    EXPECT_EQ(p.iy[k], before.iy[i]);
    EXPECT_EQ(p.iz[k], before.iz[i]);
    EXPECT_EQ(p.fx[k], 0.0);
    EXPECT_EQ(p.fy[k], 0.0);
    EXPECT_EQ(p.fz[k], 0.0);
    EXPECT_EQ(p.ffx[k], 0.0f);
    EXPECT_EQ(p.ffy[k], 0.0f);
    EXPECT_EQ(p.ffz[k], 0.0f);
  }
  EXPECT_GT(moved, p.size() / 2) << "the sort moved too few particles to test anything";
}

// The force loop's phases are race-free only if a slab's rows reach no further than the next
// slab (slab 0 also the last): checked for every stored pair, at box sizes whose layer counts
// leave each remainder modulo three, and the slabs must tile the rows.
TEST(NeighborList, SlabsTileTheRowsAndRowsReachOnlyTheNextSlab) {
  for (double L : {7.6, 9.0, 10.1, 12.5}) {  // 6, 7, 8 and 10 layers
    const md::Box box(L);
    md::Particles p =
        fixtures::random_gas(static_cast<std::size_t>(0.5 * L * L * L), box, 1.01, 1.0, 21);
    md::NeighborList list(1.1, 0.15);
    list.rebuild(p, box);
    const std::vector<std::size_t>& slab = list.slabs();
    const std::size_t slabs = slab.size() - 1;
    ASSERT_EQ(slabs % 3, 0u) << "L = " << L;
    ASSERT_EQ(slabs, 3 * (static_cast<std::size_t>(L / 1.25) / 3))
        << "one slab per layer, less the remainder";
    ASSERT_EQ(slab.front(), 0u);
    ASSERT_EQ(slab.back(), p.size());
    std::size_t pairs = 0;
    for (std::size_t s = 0; s < slabs; ++s) {
      ASSERT_LT(slab[s], slab[s + 1]) << "an empty slab at L = " << L;
      for (std::size_t i = slab[s]; i < slab[s + 1]; ++i)
        for (std::int32_t k = 0; k < list.count(i); ++k, ++pairs) {
          const auto j = static_cast<std::size_t>(list.neighbors(i)[k]);
          const bool own_or_next = j < slab[std::min(s + 2, slabs)];
          const bool wrap_to_last = s == 0 && j >= slab[slabs - 1];
          EXPECT_TRUE(own_or_next || wrap_to_last) << "row " << i << " of slab " << s << ": " << j;
        }
    }
    EXPECT_GT(pairs, p.size() / 2) << "too few pairs to test anything";
  }
}

TEST(NeighborList, ABoxOfFewerThanThreeCellsIsOneSlab) {
  const md::Box box(3.2);
  md::Particles p = fixtures::random_gas(12, box, 1.01, 1.0, 13);
  md::NeighborList list(1.1, 0.15);
  list.rebuild(p, box);
  EXPECT_EQ(list.slabs(), (std::vector<std::size_t>{0, p.size()}));
}

// The list builds' wrap (Box::wrap_step, written without branches so that its loop vectorises)
// against the plain branching form, bit for bit, on the values a drift can leave: inside the
// box, up to half a skin beyond either face, the faces themselves, the doubles next to them,
// -0, and -tiny, where x + L rounds to L and the position must become 0.
TEST(Box, WrapStepIsTheBranchingForm) {
  auto branching = [](double L, double& x) {
    const bool up = x >= L, down = x < 0;
    x = up ? x - L : down ? x + L : x;
    x = x >= L ? 0.0 : x;
    return static_cast<int>(up) - static_cast<int>(down);
  };
  for (const double L : {17.36, 55.13, 1.0 / 3.0}) {
    const md::Box box(L);
    std::vector<double> values = {0.0,       -0.0,    L,    -L * 1e-17, -1e-300,
                                  -4.9e-324, 0.5 * L, -0.1, L + 0.1};
    for (const double edge : {0.0, L}) {
      double above = edge, below = edge;
      for (int k = 0; k < 4; ++k) {
        above = std::nextafter(above, 2 * L), below = std::nextafter(below, -L);
        values.push_back(above), values.push_back(below);
      }
    }
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> drift(-0.1, L + 0.1);
    for (int k = 0; k < 10000; ++k) values.push_back(drift(rng));
    for (const double v : values) {
      double a = v, b = v;
      const int images_a = box.wrap_step(a), images_b = branching(L, b);
      EXPECT_EQ(images_a, images_b) << "x = " << v;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << "x = " << v;
      EXPECT_GE(a, 0.0);
      EXPECT_LT(a, L);
    }
  }
}

// The 32-bit offsets' limit (require_list_offsets_fit): a build of 2^32 pairs, 16 GiB of list,
// cannot run here, so the check itself is held to its boundary and its message.
TEST(NeighborList, MorePairsThanTheOffsetsAddressIsAClearError) {
  EXPECT_NO_THROW(md::require_list_offsets_fit(4294967295u));
  try {
    md::require_list_offsets_fit(4294967296u);
    FAIL() << "2^32 pairs accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("4294967296 pairs"), std::string::npos) << what;
    EXPECT_NE(what.find("[system] particles"), std::string::npos) << what;
  }
}
