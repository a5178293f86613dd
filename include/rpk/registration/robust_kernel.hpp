#pragma once
// Robust kernels (M-estimators) for iteratively reweighted least squares: Huber, Tukey biweight,
// Cauchy and Geman-McClure, with a fixed scale or one re-estimated from the residuals each iteration
// (sigma = 1.4826 * median |r|, the normal-consistent median absolute deviation; Huber 1981, Zhang 1997
// "Parameter estimation techniques: a tutorial with application to conic fitting").
#include <string>
#include <vector>

namespace rpk::registration {

enum class RobustKernel {
  none,           ///< plain least squares, weight 1
  huber,          ///< quadratic inside the scale, linear outside
  tukey,          ///< Tukey biweight: zero weight beyond the scale
  cauchy,         ///< Cauchy / Lorentzian
  geman_mcclure,  ///< Geman-McClure: redescending, as used by FGR
};

struct RobustKernelSettings {
  RobustKernel kernel = RobustKernel::none;
  double scale = 0.01;        ///< [m] kernel width k when adaptive_scale is false
  bool adaptive_scale = false;  ///< re-estimate k = tuning_constant * 1.4826 * median|r| every iteration
  double min_scale = 1e-6;    ///< [m] floor for the adaptive scale (noise-free data has MAD = 0)
};

/// IRLS weight w(r) = rho'(r) / r for residual r and kernel width k > 0.
double robust_weight(RobustKernel kernel, double residual, double scale);

/// The usual 95 %-efficiency tuning constant for `kernel` (Huber 1.345, Tukey 4.685, Cauchy 2.385,
/// Geman-McClure 1.0), in units of the residual standard deviation.
double tuning_constant(RobustKernel kernel);

/// Kernel width from residual magnitudes: tuning_constant * 1.4826 * median(|r|), at least min_scale.
/// Reorders `abs_residuals` (nth_element). Returns min_scale when the list is empty.
double adaptive_kernel_scale(RobustKernel kernel, std::vector<double>& abs_residuals, double min_scale);

/// Parses "none", "huber", "tukey", "cauchy", "geman_mcclure" (also "gm"); throws InvalidArgument.
RobustKernel parse_robust_kernel(const std::string& name);
const char* to_string(RobustKernel kernel);

}  // namespace rpk::registration
