// IRLS weights of the robust kernels and the MAD-based adaptive scale (see robust_kernel.hpp).
#include "rpk/registration/robust_kernel.hpp"

#include <algorithm>
#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk::registration {

double robust_weight(RobustKernel kernel, double r, double k) {
  const double a = std::abs(r);
  switch (kernel) {
    case RobustKernel::none: return 1.0;
    case RobustKernel::huber: return a <= k ? 1.0 : k / a;
    case RobustKernel::tukey: {
      if (a >= k) return 0.0;
      const double u = 1.0 - (a / k) * (a / k);
      return u * u;
    }
    case RobustKernel::cauchy: return 1.0 / (1.0 + (a / k) * (a / k));
    case RobustKernel::geman_mcclure: {
      // rho(r) = k^2 r^2 / (2 (k^2 + r^2))  ->  w = k^4 / (k^2 + r^2)^2
      const double d = k * k + r * r;
      return (k * k / d) * (k * k / d);
    }
  }
  return 1.0;
}

double tuning_constant(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::none: return 1.0;
    case RobustKernel::huber: return 1.345;
    case RobustKernel::tukey: return 4.685;
    case RobustKernel::cauchy: return 2.385;
    case RobustKernel::geman_mcclure: return 1.0;
  }
  return 1.0;
}

double adaptive_kernel_scale(RobustKernel kernel, std::vector<double>& abs_residuals, double min_scale) {
  if (abs_residuals.empty()) return min_scale;
  const auto mid = abs_residuals.begin() + std::ptrdiff_t(abs_residuals.size() / 2);
  std::nth_element(abs_residuals.begin(), mid, abs_residuals.end());
  const double sigma = 1.4826 * *mid;
  return std::max(min_scale, tuning_constant(kernel) * sigma);
}

RobustKernel parse_robust_kernel(const std::string& name) {
  if (name == "none" || name == "l2") return RobustKernel::none;
  if (name == "huber") return RobustKernel::huber;
  if (name == "tukey") return RobustKernel::tukey;
  if (name == "cauchy") return RobustKernel::cauchy;
  if (name == "geman_mcclure" || name == "gm") return RobustKernel::geman_mcclure;
  throw InvalidArgument("robust kernel '" + name + "': expected none, huber, tukey, cauchy or geman_mcclure");
}

const char* to_string(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::none: return "none";
    case RobustKernel::huber: return "huber";
    case RobustKernel::tukey: return "tukey";
    case RobustKernel::cauchy: return "cauchy";
    case RobustKernel::geman_mcclure: return "geman_mcclure";
  }
  return "none";
}

}  // namespace rpk::registration
