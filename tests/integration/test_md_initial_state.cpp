// The paper's initial state: no overlaps up to phi = 0.45, relaxation to Maxwell-Boltzmann, and a
// start inside the shell named as such.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "initial_state.hpp"
#include "md_fixtures.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "sonine.hpp"

using namespace granular;

namespace {

double closest_pair(const md::Particles& p, const md::Box& box) {
  double best = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = box.minimum_image(p.x[i] - p.x[j]), dy = box.minimum_image(p.y[i] - p.y[j]),
                   dz = box.minimum_image(p.z[i] - p.z[j]);
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
  return std::sqrt(best);
}

}  // namespace

TEST(InitialState, LatticeHasNoCoreOverlapUpToPhi045) {
  for (double phi : {0.10, 0.30, 0.40, 0.45}) {
    const std::size_t n = 2000;  // not 4 k^3: exercises the random vacancies too
    const md::Box box(std::cbrt(n * M_PI / 6.0 / phi));
    const md::Particles p = md::fcc_lattice(n, box, 1);
    // fcc nearest-neighbour distance at the lattice of 4 * 8^3 sites holding 2000 particles.
    const double spacing = box.L / 8.0 / std::sqrt(2.0);
    EXPECT_NEAR(closest_pair(p, box), spacing, 1e-9) << "phi = " << phi;
    EXPECT_GT(closest_pair(p, box), 1.0);
  }
}

// The lattice takes the fewest sites with c - 1 or c cells per axis: N = 2000 keeps the cubic
// 8^3 (the quick campaign's start is as it was), N = 4 c^3 fills one exactly.
TEST(InitialState, LatticeTakesTheFewestSites) {
  auto cells = [](std::size_t n) {
    const md::FccCells c = md::fcc_cells(n);
    return std::array<std::size_t, 3>{c.nx, c.ny, c.nz};
  };
  EXPECT_EQ(cells(2000), (std::array<std::size_t, 3>{8, 8, 8}));
  EXPECT_EQ(cells(500), (std::array<std::size_t, 3>{5, 5, 5}));
  EXPECT_EQ(cells(300), (std::array<std::size_t, 3>{4, 4, 5}));   // 320 sites, not 500
  EXPECT_EQ(cells(2049), (std::array<std::size_t, 3>{8, 8, 9}));  // 2304, not 2916
  EXPECT_EQ(cells(1), (std::array<std::size_t, 3>{1, 1, 1}));
  for (std::size_t n : {2u, 33u, 257u, 1000u, 4001u, 32000u}) {
    const auto c = cells(n);
    const std::size_t sites = 4 * c[0] * c[1] * c[2];
    EXPECT_GE(sites, n);
    const std::size_t big = *std::max_element(c.begin(), c.end());
    EXPECT_LT(static_cast<double>(sites) / n, static_cast<double>(big) / (big - 1)) << n;
  }
}

// N = 300 at phi = 0.40 had started on 500 sites whose nearest pairs sat at 1.035, inside the
// shell, and the relaxation ran into the core at T ~ 2000. On 4 x 4 x 5 cells the nearest sites
// are half the diagonal of the 4 x 5 face apart, outside the shell, and the melt stays near
// T0 = 1: below it by the share of the energy that the fluid's shells then hold (0.87 here;
// the kinetic temperature's fluctuation is sqrt(2/(3N)) = 4.7%), far from the old start's
// thousands.
TEST(InitialState, FewParticlesAtPhi040StartOutsideTheShell) {
  const std::size_t n = 300;
  const md::Box box(std::cbrt(n * M_PI / 6.0 / 0.40));
  const md::Particles p = md::fcc_lattice(n, box, 1);
  EXPECT_NEAR(closest_pair(p, box), 0.5 * std::hypot(box.L / 4, box.L / 5), 1e-9);
  EXPECT_GT(closest_pair(p, box), 1.1);
  md::Box relaxed_box;
  const md::Particles q = fixtures::relaxed_fluid(n, 0.40, 1.0, 2.0, 1, relaxed_box);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i)
    sum2 += q.vx[i] * q.vx[i] + q.vy[i] * q.vy[i] + q.vz[i] * q.vz[i];
  EXPECT_NEAR(sum2 / (3.0 * n), 1.0, 0.25);
}

TEST(InitialState, EqualSpeedsAndZeroMomentum) {
  for (std::size_t n : {1000u, 1001u}) {
    md::Particles p(n);
    md::assign_equal_speeds(p, 2.0, 4);
    double P[3] = {0, 0, 0}, sum2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      P[0] += p.vx[i], P[1] += p.vy[i], P[2] += p.vz[i];
      sum2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
      if (n % 2 == 0) {
        EXPECT_NEAR(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i], 6.0, 1e-12);
      }
    }
    for (double c : P) EXPECT_NEAR(c, 0.0, 1e-11);
    EXPECT_NEAR(sum2 / (3.0 * n), 2.0, 1e-12);
  }
}

// Relaxing at phi = 0.45 keeps every pair outside the core (the engine would throw otherwise).
TEST(InitialState, RelaxationAtPhi045StaysOutsideTheCore) {
  md::Box box;
  const md::Particles p = fixtures::relaxed_fluid(2048, 0.45, 1.0, 2.0, 2, box);
  EXPECT_GT(closest_pair(p, box), 1.0);
}

// Beyond the model's jamming point the lattice route still succeeds: at phi = 0.50 the fcc
// nearest-neighbour distance is 1.14 > R2, at 0.60 it is 1.073 (inside the shell, V = 1.4), and
// elastic relaxation at T = 1 stays outside the core. Above 0.74 the scene itself refuses.
TEST(InitialState, DensePackingsAtPhi050And060Succeed) {
  for (double phi : {0.50, 0.60}) {
    md::Box box;
    const md::Particles p = fixtures::relaxed_fluid(2048, phi, 1.0, 0.5, 3, box);
    EXPECT_GT(closest_pair(p, box), 1.0) << "phi = " << phi;
  }
}

// Above phi = 0.556 a full fcc lattice's nearest sites lie inside the shell, and at phi = 0.70
// (1.019 apart, V = 18 V0 a pair) their energy heats the relaxation past what dt = 0.0005 can
// step (T ~ 470 after three steps at N = 4000). The run stops with a message that names the
// start, the field and its value, and the ways out; dt = 0.0001 carries the same start through
// (so the failure is the step's, not the protocol's). Below the shell's reach the hint is absent.
TEST(InitialState, AStartInsideTheShellFailsNamingTheLattice) {
  auto scene_at = [](double phi, double dt) {
    return scene::parse_scene(fmt::format("version = 1\n[system]\nparticles = 500\n"
                                          "volume_fraction = {}\n[init]\nrelax_time = 0.05\n"
                                          "[run]\ntime = 0.01\ndt = {}\n",
                                          phi, dt),
                              "dense");
  };
  const std::string dir =
      (std::filesystem::temp_directory_path() / "granular_test_dense_start").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  md::Simulation failing(scene_at(0.70, 0.0005), dir);
  try {
    failing.run(nullptr);
    ADD_FAILURE() << "the relaxation at phi = 0.70 and dt = 0.0005 was expected to fail";
  } catch (const md::NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("inside the hard core"), std::string::npos) << what;
    EXPECT_NE(what.find("relaxation of the fcc start, whose nearest sites at [system] "
                        "volume_fraction = 0.7 are 1.019 apart, inside the shell (R2 = 1.1)"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("clears R2 below 0.556"), std::string::npos) << what;
  }
  md::Simulation small_steps(scene_at(0.70, 0.0001), dir);
  EXPECT_TRUE(small_steps.run(nullptr).complete);
  EXPECT_LT(md::fcc_nearest_site_distance(500, failing.engine().box()), 1.1);
  EXPECT_GT(md::fcc_nearest_site_distance(500, md::Box(std::cbrt(500 * M_PI / 6.0 / 0.55))), 1.1);
}

// Equal speeds have a2 = 3/5 - 1 = -0.4; elastic collisions relax the distribution to
// Maxwell-Boltzmann. After t = 20 (about 40 collisions per particle at phi = 0.1) one snapshot of
// N = 4000 velocities must have a2, a3, a4 within 5 sigma of 0, with sigma = 0.730, 0.676,
// 0.637 over sqrt(N) (delta method at MB; kinetic/sonine.hpp).
TEST(InitialState, ElasticRelaxationGivesMaxwellBoltzmann) {
  md::Box box;
  const md::Particles p = fixtures::relaxed_fluid(4000, 0.10, 1.0, 20.0, 8, box);
  kinetic::VelocityMoments m;
  for (std::size_t i = 0; i < p.size(); ++i)
    m.add(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  const auto s = m.sonine();
  const double root_n = std::sqrt(4000.0);
  EXPECT_LT(std::abs(s.a2), 5 * kinetic::kA2SnapshotSigma / root_n);
  EXPECT_LT(std::abs(s.a3), 5 * kinetic::kA3SnapshotSigma / root_n);
  EXPECT_LT(std::abs(s.a4), 5 * kinetic::kA4SnapshotSigma / root_n);
}
