// Dense packings (label: long). Above the model's jamming point (phi_J ~ 0.47) particles are
// caged: the MSD of a heated, frictional state levels off instead of growing linearly. (Started
// from the fcc lattice, the state at phi = 0.55 may stay crystalline rather than jam; either way
// the particles are caged, which is what the plateau shows.)
#include <gtest/gtest.h>

#include <cmath>

#include "md_fixtures.hpp"

using namespace granular;

// phi = 0.55 with friction and noise: the MSD between t = 20 and t = 40 grows by less than a
// tenth of a particle diameter squared (a fluid at phi = 0.10 moves ~100 in that time).
TEST(DensePacking, MsdReachesAPlateauAboveJamming) {
  md::Box box;
  md::Particles p = fixtures::relaxed_fluid(2048, 0.55, 0.5, 2.0, 4, box);
  md::Physics physics;
  physics.mu = 0.1;
  physics.xi = 0.1;
  md::Engine engine(std::move(p), box, physics);
  auto unwrapped = [&](const md::Engine& e) {
    std::vector<double> r(3 * e.particles().size());
    const auto& q = e.particles();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const auto t = static_cast<std::size_t>(q.tag[i]);
      r[3 * t] = q.x[i] + q.ix[i] * box.L, r[3 * t + 1] = q.y[i] + q.iy[i] * box.L,
            r[3 * t + 2] = q.z[i] + q.iz[i] * box.L;
    }
    return r;
  };
  const auto r0 = unwrapped(engine);
  auto msd = [&](const std::vector<double>& r) {
    double s = 0;
    for (std::size_t k = 0; k < r.size(); ++k) s += (r[k] - r0[k]) * (r[k] - r0[k]);
    return s / (r.size() / 3);
  };
  engine.run_steps(40000);  // t = 20
  const double at20 = msd(unwrapped(engine));
  engine.run_steps(40000);  // t = 40
  const double at40 = msd(unwrapped(engine));
  EXPECT_LT(at40 - at20, 0.1) << "MSD(20) = " << at20 << ", MSD(40) = " << at40;
  EXPECT_LT(at40, 0.5);
}
