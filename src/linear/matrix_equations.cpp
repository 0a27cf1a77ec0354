// M = U T U^H with T upper triangular turns each equation into one triangular solve per column
// of the transformed unknown.
#include "matrix_equations.hpp"

#include <complex>

#include "checks.hpp"

namespace twip::linear::detail {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

// M = U T U^H (complex Schur form) and the right-hand side C in those coordinates, F = U^H C U,
// for the symmetric equations below.
struct SchurCoordinates {
  MatrixXcd U, T, F;
};
SchurCoordinates InSchurCoordinates(const MatrixXd& M, const MatrixXd& C) {
  const Eigen::ComplexSchur<MatrixXcd> cs(M.cast<Complex>());
  const MatrixXcd& U = cs.matrixU();
  return {U, cs.matrixT(), U.adjoint() * C.cast<Complex>() * U};
}

}  // namespace

// Solves M' X + X M = C (continuous Lyapunov; C symmetric), M real.
MatrixXd SolveLyapunov(const MatrixXd& M, const MatrixXd& C) {
  const Index n = M.rows();
  const auto [U, T, F] = InSchurCoordinates(M, C);
  // M' = U T^H U^H, so with Y = U^H X U: T^H Y + Y T = F; column j:
  // (T^H + T_jj I) y_j = f_j - sum_{l<j} T_lj y_l, a lower-triangular system.
  MatrixXcd Y(n, n);
  const MatrixXcd Th = T.adjoint();
  for (Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = F.col(j);
    for (Index l = 0; l < j; ++l) rhs -= T(l, j) * Y.col(l);
    MatrixXcd L = Th;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  return Sym((U * Y * U.adjoint()).real());
}

// Solves X - M' X M = C (Stein / discrete Lyapunov; C symmetric), M real.
MatrixXd SolveStein(const MatrixXd& M, const MatrixXd& C) {
  const Index n = M.rows();
  const auto [U, T, F] = InSchurCoordinates(M, C);
  // Y - T^H Y T = F; column j of Y T is sum_{l<=j} y_l T_lj, so
  // (I - T_jj T^H) y_j = f_j + T^H sum_{l<j} y_l T_lj.
  MatrixXcd Y(n, n);
  const MatrixXcd Th = T.adjoint();
  for (Index j = 0; j < n; ++j) {
    Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(n);
    for (Index l = 0; l < j; ++l) acc += T(l, j) * Y.col(l);
    const Eigen::VectorXcd rhs = F.col(j) + Th * acc;
    MatrixXcd L = -T(j, j) * Th;
    L.diagonal().array() += 1.0;
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  return Sym((U * Y * U.adjoint()).real());
}

// Solves M X - X L = C (Sylvester), M, L real with disjoint spectra.
MatrixXd SolveSylvester(const MatrixXd& M, const MatrixXd& L, const MatrixXd& C) {
  const Eigen::ComplexSchur<MatrixXcd> cm(M.cast<Complex>());
  const Eigen::ComplexSchur<MatrixXcd> cl(L.cast<Complex>());
  const MatrixXcd& U = cm.matrixU();
  const MatrixXcd& T = cm.matrixT();
  const MatrixXcd& V = cl.matrixU();
  const MatrixXcd& S = cl.matrixT();
  const MatrixXcd F = U.adjoint() * C.cast<Complex>() * V;
  // T Y - Y S = F; column j: (T - S_jj I) y_j = f_j + sum_{l<j} S_lj y_l.
  MatrixXcd Y(M.rows(), L.rows());
  for (Index j = 0; j < L.rows(); ++j) {
    Eigen::VectorXcd rhs = F.col(j);
    for (Index l = 0; l < j; ++l) rhs += S(l, j) * Y.col(l);
    MatrixXcd Tj = T;
    Tj.diagonal().array() -= S(j, j);
    Y.col(j) = Tj.triangularView<Eigen::Upper>().solve(rhs);
  }
  return (U * Y * V.adjoint()).real();
}

}  // namespace twip::linear::detail
