#include "sonine.hpp"

#include <stdexcept>
#include <string>

namespace granular::kinetic {

SonineCoefficients VelocityMoments::sonine() const {
  if (n < 2)
    throw std::invalid_argument("Sonine coefficients need at least 2 velocities, got " +
                                std::to_string(static_cast<long long>(n)));
  if (!(v2 > 0)) throw std::invalid_argument("Sonine coefficients need a non-zero temperature");
  // <c^{2k}> = <v^{2k}> / (2T)^k with 2T = (2/3)<v^2>.
  const double mean_v2 = v2 / n;
  const double two_T = 2.0 * mean_v2 / 3.0;
  const double c4 = (v4 / n) / (two_T * two_T);
  const double c6 = (v6 / n) / (two_T * two_T * two_T);
  const double c8 = (v8 / n) / (two_T * two_T * two_T * two_T);
  SonineCoefficients s;
  s.a2 = c4 / (15.0 / 4.0) - 1.0;
  s.a3 = 1.0 + 3.0 * s.a2 - c6 / (105.0 / 8.0);
  s.a4 = -1.0 - 6.0 * s.a2 + 4.0 * s.a3 + c8 / (945.0 / 16.0);
  return s;
}

double a2_first_sonine_white_noise(double e) {
  return 16.0 * (1 - e) * (1 - 2 * e * e) / (241.0 - 177.0 * e + 30.0 * e * e * (1 - e));
}

double a2_first_sonine_cooling(double e) {
  return 16.0 * (1 - e) * (1 - 2 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1 - e));
}

SonineCoefficients second_sonine_white_noise(double e) {
  auto poly = [e](std::initializer_list<double> c) {  // highest power first, Horner
    double r = 0;
    for (double k : c) r = r * e + k;
    return r;
  };
  const double P = poly({240, -240, 3072, -4352, 8118, -10166, -4791, 6103});
  const double R = poly({80, -80, 416, -544, -230, 358, 49, -97});
  const double Q = poly({2800, -5600, 57200, -129280, 445190, -951564, 1474475, -2278218, 1507877});
  return {16.0 * (1 - e) * P / Q, 128.0 * (1 - e) * R / Q, 0.0};
}

}  // namespace granular::kinetic
