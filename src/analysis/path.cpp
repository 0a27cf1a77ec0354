#include "twip/analysis/path.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace twip::analysis {

CircleFit FitCircle(std::span<const double> x, std::span<const double> y) {
  const auto n = static_cast<Eigen::Index>(x.size());
  CircleFit fit;
  if (n < 3 || y.size() != x.size()) {
    fit.radius = std::numeric_limits<double>::infinity();
    return fit;
  }
  // Kasa: x^2 + y^2 + D x + E y + F = 0 is linear in (D, E, F).
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, 0) = x[i];
    A(i, 1) = y[i];
    A(i, 2) = 1;
    b(i) = -(x[i] * x[i] + y[i] * y[i]);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) {
    fit.radius = std::numeric_limits<double>::infinity();
    return fit;
  }
  const Eigen::Vector3d def = qr.solve(b);
  Eigen::Vector3d c(-def(0) / 2, -def(1) / 2, 0);
  c(2) = std::sqrt(std::max(0.0, c(0) * c(0) + c(1) * c(1) - def(2)));
  // Gauss-Newton on r_i = |p_i - centre| - R, which the algebraic fit only approximates.
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd J(n, 3);
    Eigen::VectorXd r(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double dx = x[i] - c(0), dy = y[i] - c(1);
      const double d = std::max(std::hypot(dx, dy), 1e-300);
      r(i) = d - c(2);
      J(i, 0) = -dx / d;
      J(i, 1) = -dy / d;
      J(i, 2) = -1;
    }
    const Eigen::Vector3d step = J.colPivHouseholderQr().solve(-r);
    c += step;
    if (step.norm() <= 1e-14 * (1 + c.norm())) break;
  }
  fit.cx = c(0);
  fit.cy = c(1);
  fit.radius = c(2);
  double ss = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e = std::abs(std::hypot(x[i] - c(0), y[i] - c(1)) - c(2));
    ss += e * e;
    fit.max_residual = std::max(fit.max_residual, e);
  }
  fit.rms_residual = std::sqrt(ss / static_cast<double>(n));
  return fit;
}

}  // namespace twip::analysis
