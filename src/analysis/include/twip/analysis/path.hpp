// Geometry of the path the robot draws on the floor.
#pragma once

#include <span>

namespace twip::analysis {

/// Least-squares circle through points (x_i, y_i) [m].
struct CircleFit {
  double cx = 0, cy = 0;    ///< centre [m]
  double radius = 0;        ///< [m]
  double rms_residual = 0;  ///< RMS of (distance to centre - radius) [m]
  double max_residual = 0;  ///< max |distance to centre - radius| [m]
};

/// Algebraic (Kasa) fit refined by Gauss-Newton on the geometric distances. Needs >= 3 points
/// not all on one line; returns radius = infinity for collinear points.
CircleFit FitCircle(std::span<const double> x, std::span<const double> y);

}  // namespace twip::analysis
