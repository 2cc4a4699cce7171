// The paper's initial state: no overlaps up to phi = 0.45, and relaxation to Maxwell-Boltzmann.
#include <gtest/gtest.h>

#include <cmath>

#include "md_fixtures.hpp"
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
