// The adaptive skin (skin_choice.hpp): its choice is the minimum of its cost model within its
// bounds, its census counts the list's pairs right, and an engine's skin settles on one value
// from any start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine.hpp"
#include "initial_state.hpp"
#include "md_fixtures.hpp"
#include "skin_choice.hpp"

using namespace granular;
using md::ListCensus;
using md::SkinBounds;

namespace {

// The model next_skin minimises, after a list of skin s with `census` lived `lifetime` steps:
// E1 s' + kappa / l(s'), with l(s') = lifetime s' / s and E1 the census's pairs per row in the
// outer half of the skin over s / 2 (the constant E0 left out).
double model_cost(double next, double s, const ListCensus& census, std::int64_t lifetime) {
  const double outer = static_cast<double>(census.entries - census.entries_within_half_skin);
  const double slope = outer / static_cast<double>(census.rows) / (0.5 * s);
  return slope * next + SkinBounds::kBuildCost * s / (static_cast<double>(lifetime) * next);
}

}  // namespace

// On a fine grid over the allowed interval no skin costs less than the chosen one (the cost is
// convex, so this also checks the clamps: the minimum of the interval is the clamped one). A
// choice off by a factor in the square root, or a clamp to the wrong side, fails.
TEST(SkinChoice, TheNextSkinIsTheModelsMinimumWithinItsBounds) {
  int unclamped = 0;
  for (double s : {0.02, 0.05, 0.15, 0.4})
    for (std::int64_t lifetime : {2, 20, 100, 1000})
      for (std::size_t outer : {10, 300, 3000}) {
        const ListCensus census{1000, 5000 + outer, 5000};
        const double largest = 0.3;
        const double chosen = md::next_skin(s, census, lifetime, largest);
        const double lo = std::max(0.5 * s, SkinBounds::kSmallest);
        const double hi = std::min({2.0 * s, SkinBounds::kLargest, largest});
        ASSERT_GE(chosen, std::min(lo, hi));
        ASSERT_LE(chosen, hi);
        const double best = model_cost(chosen, s, census, lifetime);
        for (int k = 0; k <= 2000; ++k) {
          const double other = lo + (hi - lo) * k / 2000.0;
          if (other < lo || other > hi) continue;
          EXPECT_LE(best, model_cost(other, s, census, lifetime) * (1 + 1e-12))
              << "s " << s << ", lifetime " << lifetime << ", outer " << outer;
        }
        unclamped += chosen > lo && chosen < hi;
      }
  EXPECT_GE(unclamped, 10) << "too few interior minima to test the formula";
}

TEST(SkinChoice, WithoutOuterPairsTheSkinDoublesUpToItsBounds) {
  const ListCensus none{1000, 800, 800};
  EXPECT_DOUBLE_EQ(md::next_skin(0.1, none, 50, 1.0), 0.2);
  EXPECT_DOUBLE_EQ(md::next_skin(0.1, none, 50, 0.17), 0.17);  // the box's bound
  EXPECT_DOUBLE_EQ(md::next_skin(0.4, none, 50, 1.0), SkinBounds::kLargest);
  const ListCensus crowded{1000, 1000000, 0};  // a very dense shell: the skin shrinks, halving
  EXPECT_DOUBLE_EQ(md::next_skin(0.1, crowded, 1000, 1.0), 0.05);
  EXPECT_DOUBLE_EQ(md::next_skin(0.012, crowded, 1000, 1.0), SkinBounds::kSmallest);
}

TEST(SkinChoice, TheLargestSkinKeepsTheListWithinHalfTheBox) {
  EXPECT_DOUBLE_EQ(md::largest_skin(md::Box(20.0), 1.1), SkinBounds::kLargest);
  const double s = md::largest_skin(md::Box(2.5), 1.1);
  EXPECT_LT(1.1 + s, 1.25);
  EXPECT_GT(1.1 + s, 1.25 - 1e-8);
}

// The census against a count over the whole list at its reference positions: all rows below
// kSampledRows, every nineteenth at N = 20000 (stride N / 1024 = 19).
TEST(SkinChoice, TheCensusCountsTheListsPairsByDistance) {
  for (std::size_t n : {1000, 20000}) {
    const md::Box box(std::cbrt(n * M_PI / 6.0 / 0.2));
    md::Engine engine(md::relaxed_lattice(n, box, 1.0, 3, md::Physics{}, 200), box, md::Physics{});
    engine.run_steps(100);
    const md::NeighborList& list = engine.neighbor_list();
    const ListCensus census = md::census_of(list, box, 1.1);
    const std::size_t stride = std::max<std::size_t>(1, n / ListCensus::kSampledRows);
    EXPECT_EQ(census.rows, (n + stride - 1) / stride);
    std::size_t entries = 0, within = 0;
    const double inner = 1.1 + 0.5 * list.skin();
    for (std::size_t i = 0; i < n; i += stride)
      for (std::int32_t k = 0; k < list.count(i); ++k) {
        const auto j = static_cast<std::size_t>(list.neighbors(i)[k]);
        const double dx = box.minimum_image(list.reference_x()[i] - list.reference_x()[j]);
        const double dy = box.minimum_image(list.reference_y()[i] - list.reference_y()[j]);
        const double dz = box.minimum_image(list.reference_z()[i] - list.reference_z()[j]);
        ++entries;
        within += std::sqrt(dx * dx + dy * dy + dz * dz) < inner;
      }
    EXPECT_EQ(census.entries, entries);
    EXPECT_EQ(census.entries_within_half_skin, within);
    EXPECT_GT(entries - within, 100u) << "too few outer pairs to test the count";
    EXPECT_GT(within, 100u);
  }
}

// The choice's fixed point does not depend on the start: a dense gas (phi 0.40, T = 1, no
// friction) from skins 0.03 and 0.3 ends on skins within 15% of each other. Each choice carries
// the noise of one list's life (about 18 steps here, +-1 of them: 6%) and of the census (2000
// rows, about one outer pair each: 2%), halved by the square root. The fixed point lies at
// 0.06 to 0.11, where a fixed skin ran fastest at this density and temperature (README,
// performance: 0.08 against 0.15 and 0.05).
TEST(SkinChoice, AnEngineSettlesOnOneSkinFromAnyStart) {
  const md::Box box(std::cbrt(2000 * M_PI / 6.0 / 0.4));
  const md::Particles start = md::relaxed_lattice(2000, box, 1.0, 4, md::Physics{}, 500);
  std::vector<double> settled;
  for (double first : {0.03, 0.3}) {
    md::Physics physics;
    physics.skin = first;
    physics.adaptive_skin = true;
    md::Engine engine(start, box, physics);
    engine.run_steps(2000);
    settled.push_back(engine.neighbor_list().skin());
  }
  EXPECT_NEAR(settled[0] / settled[1], 1.0, 0.15) << settled[0] << " against " << settled[1];
  for (double s : settled) {
    EXPECT_GT(s, 0.06);
    EXPECT_LT(s, 0.11);
  }
}
