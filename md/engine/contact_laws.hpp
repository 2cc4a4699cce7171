// The pair interaction: the shell potential, plus (as a separate law) solid friction. The pair
// loop is written once (pair_forces.hpp) and templated on the law; `kUsesVelocity` tells it to
// load velocities, so a frictionless scene compiles a loop with no friction code in it at all,
// and `kKeepsFrictionPart` to add each friction force to the particles' friction parts too
// (Particles::ffx), which only the books of the friction's work read.
#pragma once

#include <algorithm>
#include <cmath>

namespace granular::md {

// V(r) = V0 ((R2 - r)/(r - R1))^2 on R1 < r < R2, zero beyond, undefined (infinite) inside R1.
struct ShellPotential {
  double V0, R1, R2;

  double energy(double r) const {
    if (r >= R2) return 0.0;
    const double q = (R2 - r) / (r - R1);
    return V0 * q * q;
  }
  // Radial force magnitude -dV/dr = 2 V0 (R2 - R1)(R2 - r) / (r - R1)^3, positive = repulsive.
  double force(double r) const {
    if (r >= R2) return 0.0;
    const double s = r - R1;
    return 2.0 * V0 * (R2 - R1) * (R2 - r) / (s * s * s);
  }
};

// Only the conservative shell force.
struct Frictionless {
  static constexpr bool kUsesVelocity = false;
  static constexpr bool kKeepsFrictionPart = false;
  static constexpr const char* kName = "shell";
};

// Solid friction on particle i from j: -mu |F^n| g / |g| with g = v_i - v_j (the full relative
// velocity, normal part included, as in the paper). Newton's third law holds pair by pair.
//
// Zero relative velocity: the direction g/|g| is undefined and the force is defined as zero.
// Near it, an explicit step of size dt with the full force mu|F^n| would overshoot g = 0 and
// chatter; so the magnitude is capped at the value that brings g to rest within one step,
// |F| <= (m/2) |g| / dt (m/2 is the reduced mass, the pair's two half-kicks add to dt). The
// coefficient c = mu|F^n| / max(|g|, 2 mu |F^n| dt / m) is then finite everywhere, and equals the
// paper's law whenever |g| > 2 mu |F^n| dt (for thermal pairs at T ~ 1: |g| > ~0.01).
//
// kBooked: the friction parts are kept for the books (Engine::friction_work). The forces, and so
// the trajectory, are the same bits either way; unbooked, the pair loop writes three arrays fewer
// per pair, and the heating's pass two sums fewer per particle: a booked step runs at 0.79 to
// 0.93 of an unbooked one's rate at N = 32000 and 0.75 to 0.90 at N = 350000 (README,
// performance).
template <bool kBooked>
struct SolidFrictionLaw {
  static constexpr bool kUsesVelocity = true;
  static constexpr bool kKeepsFrictionPart = kBooked;
  static constexpr const char* kName = "shell+solid_friction";
  double mu;
  double dt;

  // Friction force on i is -c * g; returns c.
  double coefficient(double normal_force, double g) const {
    const double stick_speed = 2.0 * mu * normal_force * dt;
    return mu * normal_force / std::max({g, stick_speed, 1e-300});
  }
};
using SolidFriction = SolidFrictionLaw<true>;
using UnbookedSolidFriction = SolidFrictionLaw<false>;

}  // namespace granular::md
