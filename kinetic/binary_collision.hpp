// The exact binary collision of two frictional grains (beyond the paper): the relative motion,
// reduced mass m/2, through the shell V0((R2-r)/(r-R1))^2 under the conservative force and the
// solid friction mu |F^n| (v_i - v_j)/|v_i - v_j|. Friction acts along the relative velocity, so
// the motion stays in the plane of the initial separation and velocity.
#pragma once

namespace granular::kinetic {

struct FrictionalPair {
  double V0 = 10.0, R1 = 1.0, R2 = 1.1, mu = 0.1;  // m = 1
};

// Whether every collision of the pair ends. A head-on pair leaves the shell with
// e^2 = (1 - mu)/(1 + mu); at mu >= 1 the friction at its turning point, mu |F^n|, holds the
// repulsion |F^n|, so the pair comes to rest inside the shell and never separates: there is no
// outcome, and no k or D. Below 1 a pair at rest anywhere in the shell feels a net outward
// (1 - mu) |F^n|, so it always leaves.
constexpr bool collisions_end(double mu) {
  return mu >= 0 && mu < 1;
}

struct CollisionOutcome {
  double energy_lost = 0;           // Delta E = (m/4)(w^2 - w'^2), >= 0
  double exit_speed = 0;            // |g'|
  double exit_gx = 0, exit_gy = 0;  // g' in the collision plane (g = (w, 0), b along +y)
  double exit_x = 0, exit_y = 0;    // where the pair leaves the shell
  double deflection = 0;            // angle between g and g' (radians)
  double contact_time = 0;          // time spent inside r < R2
  double closest_approach = 0;      // min r
};

// Relative speed w > 0 and impact parameter b in [0, R2); error-controlled GSL rk8pd with
// relative tolerance `rtol`. Throws std::invalid_argument for w <= 0, b outside [0, R2), or a
// pair whose collisions do not end (collisions_end), and SolverFailure if the integrator fails.
CollisionOutcome collide_exactly(const FrictionalPair& pair, double w, double b,
                                 double rtol = 1e-10);

// Energy-loss cross-section sigma_E(w) = integral_0^R2 2 pi b Delta E(w, b) db.
double energy_loss_cross_section(const FrictionalPair& pair, double w, double rtol = 1e-7);

// The cooling constant of a dilute gas from the exact collision: with Maxwellian relative
// velocities (reduced mass m/2) at temperature T and contact value chi,
//   -dT/dt = (2/(3n)) (n^2/2) chi < w sigma_E(w) > = k(T) T^{3/2}.
double binary_cooling_constant(const FrictionalPair& pair, double n, double chi, double T);

// Momentum-transfer cross-section Q(w) = integral_0^R2 2 pi b (1 - g'_par / w) db, g'_par the
// exit relative velocity along the incoming one: the mean velocity a grain loses to a collision,
// per unit flux. Elastic, it is the transport cross-section integral (1 - cos chi); for inelastic
// hard spheres (1 + e)/2 pi sigma^2. Friction slows g as well as turning it, and adds to it.
double momentum_transfer_cross_section(const FrictionalPair& pair, double w, double rtol = 1e-7);

// The self-diffusion coefficient of a dilute gas from the exact collision, in the first
// Chapman-Enskog approximation: a grain's velocity relaxes at the collision-averaged rate
// nu over Maxwellian relative speeds, and
//   D = 3 T / (16 n chi mu_r Omega),  Omega = sqrt(T / (2 pi mu_r)) integral e^{-y^2} y^5 Q dy,
// with mu_r = m/2 and w = 2 y sqrt(T) (Chapman and Cowling, ch. 10); for hard spheres of
// diameter sigma, Enskog's 3 / (8 n chi sigma^2) sqrt(T / pi). White-noise heating adds no
// drift, so in its steady state D = T / nu as well.
double binary_self_diffusion(const FrictionalPair& pair, double n, double chi, double T);

// The Barker-Henderson diameter of the pair's potential at temperature T,
//   d(T) = R1 + integral_{R1}^{R2} (1 - e^{-V(r)/T}) dr:
// the diameter of the hard spheres with the same integral of the Boltzmann factor, an effective
// collision diameter between R1 (T -> infinity) and R2 (T -> 0) that shrinks as hotter grains
// press deeper into the shell (1.087 at T = 0.3, 1.073 at T = 2.1 for the paper's shell). Enskog's
// contact value taken at it, chi(phi (d/R1)^3), then falls with T, which chi at the fixed core
// diameter R1 cannot do. Throws std::invalid_argument for T <= 0.
double barker_henderson_diameter(const FrictionalPair& pair, double T);

}  // namespace granular::kinetic
