// Linear matrix equations in complex Schur coordinates (Bartels-Stewart), for the Riccati
// refinement (Lyapunov, Stein) and pole placement (Sylvester). Internal.
#pragma once

#include <Eigen/Dense>

namespace twip::linear::detail {

/// Solves M' X + X M = C (continuous Lyapunov; C symmetric), M real.
Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& M, const Eigen::MatrixXd& C);

/// Solves X - M' X M = C (Stein / discrete Lyapunov; C symmetric), M real.
Eigen::MatrixXd SolveStein(const Eigen::MatrixXd& M, const Eigen::MatrixXd& C);

/// Solves M X - X L = C (Sylvester), M, L real with disjoint spectra.
Eigen::MatrixXd SolveSylvester(const Eigen::MatrixXd& M, const Eigen::MatrixXd& L,
                               const Eigen::MatrixXd& C);

}  // namespace twip::linear::detail
