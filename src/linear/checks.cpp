#include "checks.hpp"

#include <stdexcept>

#include "twip/common/text.hpp"

namespace twip::linear::detail {

using Eigen::Index;
using Eigen::MatrixXd;

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

std::string SizeText(const MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

std::string Num(double v) { return common::FormatSignificant(v, 6); }

std::string Num(Complex z) { return common::FormatComplex(z, 6); }

MatrixXd Sym(const MatrixXd& M) { return 0.5 * (M + M.transpose()); }

void CheckFinite(const char* who, const char* name, const MatrixXd& M) {
  if (!M.allFinite()) Fail(std::string(who) + ": " + name + " has non-finite entries");
}

void CheckSystem(const char* who, const MatrixXd& A, const MatrixXd& B) {
  if (A.rows() != A.cols()) Fail(std::string(who) + ": A is " + SizeText(A) + ", must be square");
  if (A.rows() == 0) Fail(std::string(who) + ": A is empty (the system needs at least one state)");
  if (B.rows() != A.rows()) {
    Fail(std::string(who) + ": B is " + SizeText(B) + ", needs " + std::to_string(A.rows()) +
         " rows (states)");
  }
  if (B.cols() == 0) Fail(std::string(who) + ": B has no columns (the system needs an input)");
  CheckFinite(who, "A", A);
  CheckFinite(who, "B", B);
}

void CheckShape(const char* who, const char* name, const MatrixXd& M, Index rows, Index cols,
                const char* meaning) {
  if (M.rows() != rows || M.cols() != cols) {
    Fail(std::string(who) + ": " + name + " is " + SizeText(M) + ", needs " + std::to_string(rows) +
         "x" + std::to_string(cols) + " (" + meaning + ")");
  }
  CheckFinite(who, name, M);
}

}  // namespace twip::linear::detail
