#include "support/numbers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace twip::test {

double RelErr(double actual, double expected, double scale) {
  const double denom = std::max({std::abs(expected), scale, std::numeric_limits<double>::min()});
  return std::abs(actual - expected) / denom;
}

double RelErr(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  return (got - want).norm() / want.norm();
}

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

}  // namespace twip::test
