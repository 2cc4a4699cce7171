// The cooling constant k from a measured free-cooling curve. dT/dt = -k T^{3/2} integrates to
// T^{-1/2}(t) = T0^{-1/2} + (k/2) t, so k is twice the slope of a straight-line fit of T^{-1/2}
// against t (GSL's weighted-free linear fit with its covariance).
#pragma once

#include <vector>

namespace granular::kinetic {

struct CoolingFit {
  double k = 0;
  double k_error = 0;  // from the fit's residual scatter, widened by the residuals'
                       // correlation (successive rows of one run are correlated)
  double intercept = 0;
  int points = 0;
};

// Uses the rows with t > 0 and T/T(0) in [min_ratio, 1]: the law is tested over the decade the
// paper's Fig. 1 shows, not in the late tail where fluctuations dominate.
CoolingFit fit_cooling_constant(const std::vector<double>& t, const std::vector<double>& T,
                                double min_ratio = 0.1);

}  // namespace granular::kinetic
