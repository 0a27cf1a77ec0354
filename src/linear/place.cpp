// Pole placement (PlacePoles): K from a Sylvester equation A X - X L = B G with L of the
// requested poles, K = G X^-1, the best-conditioned X of a few deterministic trials.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "checks.hpp"
#include "matrix_equations.hpp"
#include "twip/linear/lqr.hpp"
#include "twip/linear/state_space.hpp"

namespace twip::linear {
namespace {

using detail::Fail;
using detail::Num;
using Eigen::Index;
using Eigen::MatrixXd;

// Requested poles as real 1x1 / 2x2 blocks: (re, im) with im > 0 standing for re +- i im.
std::vector<std::pair<double, double>> PoleBlocks(const std::vector<Complex>& poles) {
  std::vector<std::pair<double, double>> blocks;
  std::vector<Complex> upper, lower;
  for (const Complex z : poles) {
    if (!std::isfinite(z.real()) || !std::isfinite(z.imag())) {
      Fail("PlacePoles: pole " + Num(z) + " is not finite");
    }
    if (std::abs(z.imag()) <= 1e-12 * std::abs(z)) {
      blocks.emplace_back(z.real(), 0.0);
    } else {
      (z.imag() > 0 ? upper : lower).push_back(z);
    }
  }
  for (const Complex z : upper) {
    auto partner = std::find_if(lower.begin(), lower.end(), [&](Complex w) {
      return std::abs(w - std::conj(z)) <= 1e-10 * std::abs(z);
    });
    if (partner == lower.end()) {
      Fail("PlacePoles: complex pole " + Num(z) + " has no conjugate partner");
    }
    lower.erase(partner);
    blocks.emplace_back(z.real(), z.imag());
  }
  if (!lower.empty())
    Fail("PlacePoles: complex pole " + Num(lower.front()) + " has no conjugate partner");
  std::sort(blocks.begin(), blocks.end());  // equal poles adjacent
  return blocks;
}

// Real matrix with the requested eigenvalues: block diagonal, with copy k >= m of a repeated
// block coupled to copy k - m by an identity block above the diagonal (Jordan chains), so that
// no eigenvalue needs more than m independent eigenvectors.
MatrixXd PoleMatrix(const std::vector<std::pair<double, double>>& blocks, Index n, Index m) {
  MatrixXd L = MatrixXd::Zero(n, n);
  std::vector<Index> offset;
  Index at = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const auto [re, im] = blocks[b];
    offset.push_back(at);
    const Index size = im > 0 ? 2 : 1;
    L.block(at, at, size, size) = re * MatrixXd::Identity(size, size);
    if (im > 0) {
      L(at, at + 1) = im;
      L(at + 1, at) = -im;
    }
    // Copies of this block so far: b - first; couple to the copy m places back.
    std::size_t first = b;
    while (first > 0 && blocks[first - 1] == blocks[b]) --first;
    if (b - first >= static_cast<std::size_t>(m)) {
      L.block(offset[b - static_cast<std::size_t>(m)], at, size, size).setIdentity();
    }
    at += size;
  }
  return L;
}

// Largest distance from a requested pole to its (greedily) matched achieved pole.
double PoleMismatch(const std::vector<Complex>& achieved, std::vector<Complex> requested) {
  std::vector<bool> used(achieved.size(), false);
  double worst = 0;
  for (const Complex z : requested) {
    std::size_t best = 0;
    double dist = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < achieved.size(); ++i) {
      if (!used[i] && std::abs(achieved[i] - z) < dist) {
        dist = std::abs(achieved[i] - z);
        best = i;
      }
    }
    used[best] = true;
    worst = std::max(worst, dist);
  }
  return worst;
}

MatrixXd RandomMatrix(Index rows, Index cols, std::mt19937& gen) {
  std::normal_distribution<double> normal(0, 1);
  MatrixXd M(rows, cols);
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) M(i, j) = normal(gen);
  return M;
}

}  // namespace

Eigen::MatrixXd PlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const std::vector<Complex>& poles) {
  detail::CheckSystem("PlacePoles", A, B);
  const Index n = A.rows(), m = B.cols();
  if (static_cast<Index>(poles.size()) != n) {
    Fail("PlacePoles: " + std::to_string(poles.size()) + " poles requested, need " +
         std::to_string(n) + " (one per state)");
  }
  const auto blocks = PoleBlocks(poles);
  linear::StateSpace sys;
  sys.A = A;
  sys.B = B;
  sys.C = MatrixXd(0, n);
  sys.D = MatrixXd(0, m);
  if (const int rank = linear::ControllabilityRank(sys); rank < n) {
    Fail("PlacePoles: (A, B) is not controllable (controllability rank " + std::to_string(rank) +
         " of " + std::to_string(n) + "), so not every pole can be placed");
  }
  const MatrixXd L = PoleMatrix(blocks, n, m);
  // Scale of the spectrum, for the relative pole check.
  double scale = 0;
  for (const Complex z : poles) scale = std::max(scale, std::abs(z));
  for (const Complex z : linear::Eigenvalues(A)) scale = std::max(scale, std::abs(z));
  if (scale == 0) scale = A.norm() > 0 ? A.norm() : 1.0;

  // Deterministic attempts in batches of 8: first K0 = 0 with different G, then with a
  // preliminary feedback K0 (for requested poles that are eigenvalues of A). Within the first
  // batch that succeeds, keep the gain whose X is best conditioned (the closed loop's
  // eigenvector matrix, so the most robust placement).
  MatrixXd best;
  double best_cond = std::numeric_limits<double>::infinity();
  double best_miss = std::numeric_limits<double>::infinity();
  const double k0_scale = (A.norm() + scale) / B.norm();
  for (int attempt = 0; attempt < 32; ++attempt) {
    std::mt19937 gen(1000u + static_cast<unsigned>(attempt));
    const MatrixXd K0 =
        attempt < 8 ? MatrixXd::Zero(m, n) : MatrixXd(k0_scale * RandomMatrix(m, n, gen));
    const MatrixXd G = RandomMatrix(m, n, gen);
    const MatrixXd X = detail::SolveSylvester(A - B * K0, L, B * G);
    if (X.allFinite()) {
      const Eigen::JacobiSVD<MatrixXd> svd(X);
      const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
      if (cond < 1e12) {
        // K = K0 + G X^-1: X' (K - K0)' = G'.
        const MatrixXd K =
            K0 + MatrixXd(X.transpose().partialPivLu().solve(G.transpose())).transpose();
        const double miss = PoleMismatch(linear::Eigenvalues(A - B * K), poles) / scale;
        best_miss = std::min(best_miss, miss);
        if (miss <= 1e-6 && cond < best_cond) {
          best = K;
          best_cond = cond;
        }
      }
    }
    if (attempt % 8 == 7 && best.size() != 0) return best;
  }
  Fail("PlacePoles: could not place the poles to 1e-6 relative (best miss " + Num(best_miss) +
       "): the requested closed loop is too ill-conditioned (many poles per input, or poles "
       "repeated more often than there are inputs)");
}

}  // namespace twip::linear
