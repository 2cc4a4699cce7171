// The shell potential and the pair kernel against slow, obvious references.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "engine.hpp"
#include "md_fixtures.hpp"
#include "particle_passes.hpp"

using namespace granular;

// F = -dV/dr across the whole shell, by a central difference with step h: the truncation error is
// V''' h^2 / 6 and the rounding error eps V / h, both far below 1e-6 relative for h = 1e-7 away
// from the core; near the core (r - R1 = 1e-3) V''' ~ V/(r-R1)^3 grows, so h scales with r - R1.
TEST(ShellPotential, ForceIsMinusTheDerivativeOfTheEnergy) {
  const md::ShellPotential shell{10.0, 1.0, 1.1};
  for (double r = 1.001; r < 1.0999; r += 0.0005) {
    const double h = 1e-5 * (r - shell.R1);
    const double numeric = -(shell.energy(r + h) - shell.energy(r - h)) / (2 * h);
    EXPECT_NEAR(shell.force(r) / numeric, 1.0, 1e-7) << "r = " << r;
  }
  EXPECT_EQ(shell.force(1.1), 0.0);
  EXPECT_EQ(shell.energy(1.2), 0.0);
  // THEORY.md, section 1: V = 10 at r = 1.05.
  EXPECT_NEAR(shell.energy(1.05), 10.0, 1e-12);
}

namespace {

// O(N^2) minimum-image reference of the same physics, written independently of the kernel.
// `friction` receives the friction part alone.
void reference_forces(const md::Particles& p, const md::Box& box, const md::ShellPotential& shell,
                      double mu, double dt, std::vector<double>& f, std::vector<double>& friction) {
  const std::size_t n = p.size();
  f.assign(3 * n, 0.0);
  friction.assign(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      double d[3] = {box.minimum_image(p.x[i] - p.x[j]), box.minimum_image(p.y[i] - p.y[j]),
                     box.minimum_image(p.z[i] - p.z[j])};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (r >= shell.R2) continue;
      const double F = shell.force(r);
      const double g[3] = {p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]};
      const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      for (int a = 0; a < 3; ++a) {
        double q = 0.0;
        if (mu > 0 && gn > 2 * mu * F * dt)
          q = -mu * F * g[a] / gn;
        else if (mu > 0)
          q = -g[a] / (2 * dt);  // the documented cap near g = 0
        f[3 * i + a] += F * d[a] / r + q;
        friction[3 * i + a] += q;
      }
    }
}

void expect_kernel_matches_reference(md::Particles p, const md::Box& box, double mu) {
  md::Physics physics;
  if (mu > 0) physics.mu = mu;
  md::Engine engine(p, box, physics);  // computes forces at construction (after sorting)
  std::vector<double> ref, ref_friction;
  reference_forces(engine.particles(), box, physics.shell, mu, physics.dt, ref, ref_friction);
  // The engine's own forces, and, since it zeroes the friction parts once it has booked them,
  // the kernel once more on its sorted particles and list for those.
  const md::Particles& q = engine.particles();
  md::Particles kept = q;
  if (mu > 0) {
    md::zero_forces(kept, 0, kept.size());
    md::compute_pair_forces(kept, engine.neighbor_list(), box, physics.shell,
                            md::SolidFriction{mu, physics.dt});
  }
  int interacting = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double scale =
        1.0 + std::abs(ref[3 * i]) + std::abs(ref[3 * i + 1]) + std::abs(ref[3 * i + 2]);
    EXPECT_NEAR(q.fx[i], ref[3 * i], 1e-11 * scale);
    EXPECT_NEAR(q.fy[i], ref[3 * i + 1], 1e-11 * scale);
    EXPECT_NEAR(q.fz[i], ref[3 * i + 2], 1e-11 * scale);
    interacting += ref[3 * i] != 0.0;
    // The friction part, kept in single precision to book the friction work: float rounding
    // of each term and of the sum, a few 1e-7 of the terms' magnitudes.
    if (mu > 0) {
      const float* ff[3] = {kept.ffx.data(), kept.ffy.data(), kept.ffz.data()};
      EXPECT_EQ(kept.fx[i], q.fx[i]);
      EXPECT_EQ(q.ffx[i], 0.0f) << "the engine zeroes the friction parts between steps";
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(ff[c][i], ref_friction[3 * i + c], 1e-5 * scale) << "particle " << i;
    }
  }
  EXPECT_GT(interacting, static_cast<int>(q.size() / 10)) << "too few pairs to test anything";
}

}  // namespace

TEST(PairKernel, MatchesTheQuadraticReferenceOnRandomGases) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const md::Box box(9.0);  // 3 cells per side: the smallest cell-list case
    md::Particles p = fixtures::random_gas(300, box, 1.01, 1.0, seed);
    expect_kernel_matches_reference(p, box, 0.0);
    expect_kernel_matches_reference(p, box, 0.1);
  }
}

TEST(PairKernel, MatchesTheReferenceAcrossFacesEdgesAndCorners) {
  // For each of the 7 directions to a face, an edge and the corner: a particle 0.02 inside the
  // low faces, and a partner across the periodic boundary at a shell distance 1.03 to 1.08.
  const md::Box box(8.0);
  const double dirs[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},
                             {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  md::Particles p(14);
  for (int k = 0; k < 7; ++k) {
    const double norm =
        std::sqrt(dirs[k][0] * dirs[k][0] + dirs[k][1] * dirs[k][1] + dirs[k][2] * dirs[k][2]);
    const double d = 1.03 + 0.008 * k;
    double a[3], b[3];
    for (int c = 0; c < 3; ++c) {
      // Off the boundary directions, spread the pairs apart so that they do not interact.
      a[c] = dirs[k][c] != 0 ? 0.02 : 1.5 + 1.6 * k * (c + 1) / 3.0;
      b[c] = a[c] - d * dirs[k][c] / norm;
      box.wrap(a[c]);
      box.wrap(b[c]);
    }
    p.x[2 * k] = a[0], p.y[2 * k] = a[1], p.z[2 * k] = a[2];
    p.x[2 * k + 1] = b[0], p.y[2 * k + 1] = b[1], p.z[2 * k + 1] = b[2];
  }
  for (int i = 0; i < 14; ++i) p.vx[i] = 0.1 * i, p.vy[i] = -0.05 * i, p.vz[i] = 0.02 * (i % 3);
  expect_kernel_matches_reference(p, box, 0.0);
  expect_kernel_matches_reference(p, box, 0.1);
}

namespace {

// What a run checked in expect_forces_of_reference_while_running.
struct RunChecks {
  int compared = 0;           // states whose forces were compared
  int builds_crossed = 0;     // steps that built a list
  std::vector<double> skins;  // the skins the lists had, each once
};

// Steps `engine` (mu = 0) and every 100th step, where some particle lies outside the box,
// compares its forces with the reference's on the wrapped positions; every step, each particle's
// unwrapped path must move less than `step_move`.
RunChecks expect_forces_of_reference_while_running(md::Engine& engine, int steps,
                                                   double step_move) {
  const md::Box& box = engine.box();
  const md::Physics& physics = engine.physics();
  auto unwrapped = [&box](const md::Particles& p) {  // by tag: a build re-sorts the particles
    std::vector<double> u(3 * p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto t = static_cast<std::size_t>(p.tag[i]);
      u[3 * t] = p.x[i] + p.ix[i] * box.L;
      u[3 * t + 1] = p.y[i] + p.iy[i] * box.L;
      u[3 * t + 2] = p.z[i] + p.iz[i] * box.L;
    }
    return u;
  };
  RunChecks checks;
  std::vector<double> before = unwrapped(engine.particles());
  for (int step = 0; step < steps; ++step) {
    const std::int64_t builds = engine.neighbor_list().builds();
    engine.step();
    const md::Particles& p = engine.particles();
    const std::vector<double> after = unwrapped(p);
    for (std::size_t k = 0; k < after.size(); ++k)
      EXPECT_LT(std::abs(after[k] - before[k]), step_move) << "step " << step << ", coord " << k;
    before = after;
    checks.builds_crossed += engine.neighbor_list().builds() > builds;
    const double skin = engine.neighbor_list().skin();
    if (std::find(checks.skins.begin(), checks.skins.end(), skin) == checks.skins.end())
      checks.skins.push_back(skin);
    const double slack = 0.5 * skin + step_move;
    std::size_t outside = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (double c : {p.x[i], p.y[i], p.z[i]}) {
        EXPECT_GT(c, -slack);
        EXPECT_LT(c, box.L + slack);
        outside += c < 0 || c >= box.L;
      }
    if (outside == 0 || step % 100 != 0) continue;
    md::Particles wrapped = p;
    for (std::size_t i = 0; i < p.size(); ++i)
      box.wrap(wrapped.x[i]), box.wrap(wrapped.y[i]), box.wrap(wrapped.z[i]);
    std::vector<double> ref, ref_friction;
    reference_forces(wrapped, box, physics.shell, 0.0, physics.dt, ref, ref_friction);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double scale =
          1.0 + std::abs(ref[3 * i]) + std::abs(ref[3 * i + 1]) + std::abs(ref[3 * i + 2]);
      EXPECT_NEAR(p.fx[i], ref[3 * i], 1e-11 * scale) << "step " << step;
      EXPECT_NEAR(p.fy[i], ref[3 * i + 1], 1e-11 * scale) << "step " << step;
      EXPECT_NEAR(p.fz[i], ref[3 * i + 2], 1e-11 * scale) << "step " << step;
    }
    ++checks.compared;
  }
  return checks;
}

}  // namespace

// The engine wraps positions only at its list builds, so between builds a particle near a face
// lies up to half the skin (plus a step) outside [0, L). Its forces must still be the
// minimum-image forces of the wrapped positions, and its unwrapped path x + ix L continuous
// across the builds that wrap it. A gas at T = 4 crosses the faces often. A step moves a
// particle by less than 0.05 (|v| < 100; the random gas starts with the shells compressed),
// where a wrap booked wrongly would show a jump of L = 9.
TEST(PairKernel, MatchesTheReferenceWhilePositionsLieOutsideTheBox) {
  const md::Box box(9.0);
  md::Engine engine(fixtures::random_gas(300, box, 1.01, 4.0, 5), box, md::Physics{});
  const RunChecks checks = expect_forces_of_reference_while_running(engine, 3000, 0.05);
  EXPECT_GE(checks.compared, 10) << "too few states with particles outside the box";
  EXPECT_GE(checks.builds_crossed, 10) << "too few builds to test the wrap";
}

// An adaptive skin changes the list's range from one build to the next (skin_choice.hpp): each
// list must still hold every pair within R2 until the next build, and the wrap must follow the
// trigger of the skin in force. The hot gas cools as its compressed shells relax, so the skin
// moves over the run.
TEST(PairKernel, AdaptiveListsKeepTheReferenceForces) {
  const md::Box box(9.0);
  md::Physics physics;
  physics.adaptive_skin = true;
  md::Engine engine(fixtures::random_gas(300, box, 1.01, 4.0, 5), box, physics);
  const RunChecks checks = expect_forces_of_reference_while_running(engine, 3000, 0.05);
  EXPECT_GE(checks.compared, 10) << "too few states with particles outside the box";
  EXPECT_GE(checks.builds_crossed, 10) << "too few builds";
  EXPECT_GE(checks.skins.size(), 4u) << "the skin hardly moved: nothing was tested";
}

// The forces sum to zero but for double rounding. So do the friction parts kept for the books,
// in single precision: each particle's is the float sum of its pairs' terms, a few roundings of
// 2^-24 = 6e-8 of its magnitude, so |sum f^f| stays under 1e-6 sum |f^f| (measured: 3e-10
// to 1.1e-9); Engine::book_friction_work leaves out the mean velocity's work on that sum on this
// bound. A pair's term given to one partner only would leave it at the order of sum |f^f| / pairs.
TEST(PairKernel, FrictionObeysNewtonsThirdLaw) {
  const md::Box box(9.0);
  md::Physics physics;
  physics.mu = 0.3;
  md::Engine engine(fixtures::random_gas(400, box, 1.01, 1.0, 7), box, physics);
  const md::Particles& p = engine.particles();
  double total[3] = {0, 0, 0}, scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    total[0] += p.fx[i], total[1] += p.fy[i], total[2] += p.fz[i];
    scale += std::abs(p.fx[i]);
  }
  for (double t : total) EXPECT_NEAR(t, 0.0, 1e-13 * scale);

  md::Particles kept = p;  // the engine zeroes its friction parts once booked: computed anew
  md::zero_forces(kept, 0, kept.size());
  md::compute_pair_forces(kept, engine.neighbor_list(), box, physics.shell,
                          md::SolidFriction{*physics.mu, physics.dt});
  double friction_total[3] = {0, 0, 0}, friction_scale = 0;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    friction_total[0] += kept.ffx[i], friction_total[1] += kept.ffy[i];
    friction_total[2] += kept.ffz[i];
    friction_scale += std::abs(kept.ffx[i]) + std::abs(kept.ffy[i]) + std::abs(kept.ffz[i]);
  }
  ASSERT_GT(friction_scale, 1.0) << "no friction to test";
  for (double t : friction_total) EXPECT_NEAR(t, 0.0, 1e-6 * friction_scale);
}

// Each force is summed in an order fixed by the list's slabs, whichever thread runs which slab:
// one, two and three threads give the same bits (with three, each thread owns one slab of each
// phase, and every slab waits on another thread's). A box of 14.5 has 11 layers, so 9 slabs;
// 1500 particles, above the size from which the loop runs in parallel.
TEST(PairKernel, ForcesAreBitwiseTheSameOnOneTwoAndThreeThreads) {
  const md::Box box(14.5);
  const md::Particles gas = fixtures::random_gas(1500, box, 1.01, 1.0, 8);
  md::Physics physics;
  physics.mu = 0.2;
  std::vector<std::vector<double>> forces;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    md::Engine engine(gas, box, physics);
    const md::Particles& p = engine.particles();
    std::vector<double> f(p.fx);
    f.insert(f.end(), p.fy.begin(), p.fy.end());
    f.insert(f.end(), p.fz.begin(), p.fz.end());
    f.insert(f.end(), p.ffx.begin(), p.ffx.end());
    forces.push_back(f);
  }
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(forces[0], forces[1]);
  EXPECT_EQ(forces[0], forces[2]);
  EXPECT_GT(std::count_if(forces[0].begin(), forces[0].end(), [](double f) { return f != 0; }),
            300);
}

#if GRANULAR_AVX2_KERNELS
namespace {

// Forces of every row by one form of the rows, in three row ranges in turn (as slabs
// are run), from zero: fx, fy, fz, then the friction parts.
template <class Law, class Rows>
std::vector<double> forces_by(md::Particles p, bool& core, Rows&& rows) {
  const std::size_t n = p.size();
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.fz.begin(), p.fz.end(), 0.0);
  p.enable_friction_forces();
  const md::PairArrays a = md::PairArrays::of<Law>(p);
  core = false;
  for (std::size_t part = 0; part < 3; ++part)
    core = rows(a, n * part / 3, n * (part + 1) / 3) || core;
  std::vector<double> f(p.fx);
  f.insert(f.end(), p.fy.begin(), p.fy.end());
  f.insert(f.end(), p.fz.begin(), p.fz.end());
  f.insert(f.end(), p.ffx.begin(), p.ffx.end());
  f.insert(f.end(), p.ffy.begin(), p.ffy.end());
  f.insert(f.end(), p.ffz.begin(), p.ffz.end());
  return f;
}

// Each vector form of the rows built (AVX-512, AVX2) against the scalar rows, bit for bit, for
// both laws; returns the number of nonzero force components, so that a caller can check that
// there was something to compare.
long expect_vector_rows_give_the_scalar_bits(md::Particles p, const md::Box& box,
                                             bool expect_core) {
  const md::Physics physics;
  md::NeighborList list(physics.shell.R2, physics.skin);
  list.rebuild(p, box);
  // Equal velocities in a few listed pairs: g = 0, the friction law's capped branch.
  for (std::size_t i = 0; i < p.size(); i += 7)
    if (list.count(i) > 0) {
      const std::int32_t j = list.neighbors(i)[0];
      p.vx[j] = p.vx[i], p.vy[j] = p.vy[i], p.vz[j] = p.vz[i];
    }
  long nonzero = 0;
  auto compare = [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    bool core_scalar = false;
    const auto scalar = forces_by<Law>(p, core_scalar, [&](auto& a, auto begin, auto end) {
      return md::pair_rows(a, list, box, physics.shell, law, begin, end);
    });
    EXPECT_EQ(core_scalar, expect_core);
    auto expect_scalar_bits = [&](const char* form, auto&& rows) {
      bool core_vector = false;
      const auto vector = forces_by<Law>(p, core_vector, rows);
      EXPECT_EQ(scalar, vector) << form << ", " << Law::kName << " keeps friction part "
                                << Law::kKeepsFrictionPart;
      EXPECT_EQ(core_vector, expect_core) << form;
    };
#if GRANULAR_AVX512_KERNELS
    expect_scalar_bits("AVX-512", [&](auto& a, auto begin, auto end) {
      return md::pair_rows_avx512(a, list, box, physics.shell, law, begin, end);
    });
#endif
    expect_scalar_bits("AVX2", [&](auto& a, auto begin, auto end) {
      return md::pair_rows_avx2(a, list, box, physics.shell, law, begin, end);
    });
    nonzero += std::count_if(scalar.begin(), scalar.end(), [](double f) { return f != 0; });
  };
  compare(md::Frictionless{});
  compare(md::SolidFriction{0.2, physics.dt});
  compare(md::UnbookedSolidFriction{0.2, physics.dt});
  return nonzero;
}

}  // namespace
#endif

// The vector rows (pair_rows_vector.hpp: AVX-512, AVX2) must give the scalar rows' bits: the
// golden trajectories, and builds on CPUs of either width or neither, rest on it. A dense fluid
// (rows longer than a vector, chunks of 128 entries split across rows), a dilute gas (a vector's
// entries spanning more rows than its window of row coordinates, which are then gathered), and a
// pair inside the core, which all must report.
TEST(PairKernel, VectorRowsGiveTheScalarRowsBits) {
#if !GRANULAR_AVX2_KERNELS
  GTEST_SKIP() << "built without AVX2";
#else
  md::Box dense_box;
  const md::Particles dense = fixtures::relaxed_fluid(2000, 0.40, 1.0, 0.5, 3, dense_box);
  EXPECT_GT(expect_vector_rows_give_the_scalar_bits(dense, dense_box, false), 12000);  // of 24000
  const md::Box dilute_box(24.0);
  const md::Particles dilute = fixtures::random_gas(700, dilute_box, 1.01, 1.0, 4);
  EXPECT_GT(expect_vector_rows_give_the_scalar_bits(dilute, dilute_box, false), 300);
  md::Particles overlapping = dilute;
  overlapping.x[1] = overlapping.x[0] + 0.98, overlapping.y[1] = overlapping.y[0];
  overlapping.z[1] = overlapping.z[0];
  dilute_box.wrap(overlapping.x[1]);
  expect_vector_rows_give_the_scalar_bits(overlapping, dilute_box, true);
#endif
}
