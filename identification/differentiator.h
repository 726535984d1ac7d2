#pragma once
/// Zero-phase smoothing differentiator (Savitzky-Golay): at each sample, a
/// least-squares polynomial of degree `order` over `window` samples centred
/// on it, differentiated there. Centred windows add no phase lag; near the
/// ends the window slides inward (same polynomial fit, evaluated off-centre).

#include <string>
#include <vector>

namespace asmc::ident {

struct DifferentiatorOptions {
  int window = 21;  ///< samples, odd, > order
  int order = 3;    ///< polynomial degree, >= 1
  std::string Validate() const;
};

/// dy/dt of uniformly sampled y with period dt. Needs y.size() >= window.
std::vector<double> SmoothDerivative(const std::vector<double>& y, double dt,
                                     const DifferentiatorOptions& options);
/// The smoothed y itself (same fit, value instead of slope).
std::vector<double> SmoothValue(const std::vector<double>& y, const DifferentiatorOptions& options);

}  // namespace asmc::ident
