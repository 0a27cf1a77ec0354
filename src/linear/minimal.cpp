#include "twip/linear/minimal.hpp"

#include <Eigen/Dense>
#include <string>

namespace twip::linear {
namespace {

// Orthonormal basis of span{v, M v, M^2 v, ...} (Arnoldi, classical Gram-Schmidt applied twice).
Eigen::MatrixXd KrylovBasis(const Eigen::MatrixXd& M, const Eigen::VectorXd& v, double rtol) {
  const Eigen::Index n = M.rows();
  Eigen::MatrixXd V(n, 0);
  const double v_norm = v.norm();
  if (v_norm == 0) return V;
  const double m_norm = M.norm();
  Eigen::VectorXd w = v / v_norm;
  for (Eigen::Index k = 0; k < n; ++k) {
    V.conservativeResize(n, k + 1);
    V.col(k) = w;
    Eigen::VectorXd next = M * w;
    const double scale = next.norm();
    for (int pass = 0; pass < 2; ++pass) next -= V * (V.transpose() * next);
    // A new direction must stand out from round-off of M w, itself ~ eps |M| |w|.
    if (next.norm() <= rtol * std::max(m_norm, scale)) break;
    w = next.normalized();
  }
  return V;
}

}  // namespace

StateSpace MinimalChannel(const StateSpace& sys, int input, int output, double rtol) {
  sys.Validate();
  if (input < 0 || input >= sys.inputs() || output < 0 || output >= sys.outputs()) {
    throw std::invalid_argument("MinimalChannel: channel index out of range");
  }
  // Balance A by an exact diagonal similarity (powers of 2), so that the tolerances compare
  // like with like.
  const Eigen::VectorXd d = BalancingScale(sys.A);
  const Eigen::MatrixXd A = d.cwiseInverse().asDiagonal() * sys.A * d.asDiagonal();
  const Eigen::VectorXd b = d.cwiseInverse().asDiagonal() * sys.B.col(input);
  const Eigen::RowVectorXd c = sys.C.row(output) * d.asDiagonal();

  const Eigen::MatrixXd Vc = KrylovBasis(A, b, rtol);  // controllable part
  const Eigen::MatrixXd Ac = Vc.transpose() * A * Vc;
  const Eigen::VectorXd bc = Vc.transpose() * b;
  const Eigen::RowVectorXd cc = c * Vc;
  const Eigen::MatrixXd Vo = KrylovBasis(Ac.transpose(), cc.transpose(), rtol);  // observable

  StateSpace m;
  m.A = Vo.transpose() * Ac * Vo;
  m.B = Vo.transpose() * bc;
  m.C = cc * Vo;
  m.D = sys.D.block(output, input, 1, 1);
  for (Eigen::Index i = 0; i < m.A.rows(); ++i) {
    m.state_names.push_back("z" + std::to_string(i + 1));
    m.state_units.push_back("");
  }
  if (!sys.input_names.empty()) m.input_names = {sys.input_names[input]};
  if (!sys.input_units.empty()) m.input_units = {sys.input_units[input]};
  if (!sys.output_names.empty()) m.output_names = {sys.output_names[output]};
  if (!sys.output_units.empty()) m.output_units = {sys.output_units[output]};
  return m;
}

}  // namespace twip::linear
