// Statistics of a sweep's results: quantiles of the runs' metrics and the standard normal CDF.
#pragma once

#include <vector>

namespace twip::sweep {

/// Quantile q in [0, 1] of sorted values, linear interpolation between order statistics; NaN for
/// no values.
double Quantile(const std::vector<double>& sorted, double q);

/// Standard normal CDF: P(Z <= z) for Z ~ N(0, 1).
double NormalCdf(double z);

}  // namespace twip::sweep
