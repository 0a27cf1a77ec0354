// The argument checks and message helpers that the linear solvers share. Internal.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "twip/linear/state_space.hpp"

namespace twip::linear::detail {

/// Throws std::invalid_argument(message).
[[noreturn]] void Fail(const std::string& message);

/// "3x2"
std::string SizeText(const Eigen::MatrixXd& M);

/// v, or z as "re+imj", to 6 significant digits, for messages.
std::string Num(double v);
std::string Num(Complex z);

/// (M + M') / 2
Eigen::MatrixXd Sym(const Eigen::MatrixXd& M);

/// Fails with "WHO: NAME has non-finite entries" unless every entry of M is finite.
void CheckFinite(const char* who, const char* name, const Eigen::MatrixXd& M);

/// A square with at least one state, B n x m with at least one input; both finite.
void CheckSystem(const char* who, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

/// M is rows x cols (MEANING names the dimensions in the message) and finite.
void CheckShape(const char* who, const char* name, const Eigen::MatrixXd& M, Eigen::Index rows,
                Eigen::Index cols, const char* meaning);

}  // namespace twip::linear::detail
