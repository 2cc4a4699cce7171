// Enskog kinetic theory of hard spheres in 3D (THEORY.md, section 3).
#pragma once

#include <cmath>
#include <numbers>

namespace granular::kinetic {

// Carnahan-Starling contact value of the pair correlation: chi(0.1) = 1.303155, chi(0.4)
// = 3.703704.
inline double chi_carnahan_starling(double phi) {
  return (1.0 - 0.5 * phi) / ((1.0 - phi) * (1.0 - phi) * (1.0 - phi));
}

// Collision frequency omega = 4 sqrt(pi) chi n sigma^2 sqrt(T/m).
inline double enskog_collision_frequency(double n, double sigma, double chi, double T,
                                         double m = 1.0) {
  return 4.0 * std::sqrt(std::numbers::pi) * chi * n * sigma * sigma * std::sqrt(T / m);
}

// The paper's heuristic cooling constant k = (mu/d) omega(T0)/sqrt(T0), d = 3 (independent of T0).
inline double heuristic_cooling_constant(double mu, double n, double sigma, double chi) {
  return mu / 3.0 * enskog_collision_frequency(n, sigma, chi, 1.0);
}

}  // namespace granular::kinetic
