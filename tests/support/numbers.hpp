// Relative errors of computed values, and the format of measured numbers in the test report.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace twip::test {

/// |actual - expected| relative to max(|expected|, scale): `scale` is the size of the terms
/// that `expected` is computed from, below which an error is judged against that size instead.
double RelErr(double actual, double expected, double scale);

/// ||got - want|| / ||want|| in the Frobenius norm.
double RelErr(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want);

/// `v` in scientific notation with 4 significant digits ("1.234e-05"): the form in which tests
/// record measured numbers with RecordProperty (they go to --gtest_output=xml), not print them.
std::string Sci(double v);

}  // namespace twip::test
