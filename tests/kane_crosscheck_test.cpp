// Cross-check of the C++ model against an independent derivation of the same system with SymPy's
// KanesMethod (tests/kane/kane_reference.py; its --print shows the derived equations).
//
// The reference is a CSV with one random case per row (parameters, state, input, expected
// accelerations, energies and contact forces). CTest produces it with the fixture test
// `kane_reference` (FIXTURES_SETUP kane) before these tests run. Its path is the compile
// definition TWIP_KANE_CSV (the build tree's tests/kane_reference.csv); the environment variable
// TWIP_KANE_CSV, if set, overrides it, e.g. to run ./test_kane by hand on another file:
//   /usr/bin/python3 tests/kane/kane_reference.py --seed 7 --out /tmp/k.csv
//   TWIP_KANE_CSV=/tmp/k.csv build-kane/tests/test_kane
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/numbers.hpp"
#include "twip/model/dynamics.hpp"

#ifndef TWIP_KANE_CSV
#error "TWIP_KANE_CSV must name the reference CSV written by tests/kane/kane_reference.py"
#endif

namespace twip {
namespace {

using namespace twip::test;

constexpr double kRelTol = 1e-9;
constexpr std::size_t kMinRows = 200;

std::string CsvPath() {
  const char* env = std::getenv("TWIP_KANE_CSV");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(TWIP_KANE_CSV);
}

/// The reference table: column name -> index, and the rows of numbers.
struct Table {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<double>> rows;
};

std::vector<std::string> SplitCsvLine(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();  // tolerate CRLF line ends
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  return cells;
}

Table ReadTable(const std::string& path) {
  Table t;
  std::ifstream in(path);
  if (!in) return t;
  std::string line;
  if (!std::getline(in, line)) return t;
  const std::vector<std::string> header = SplitCsvLine(line);
  for (std::size_t i = 0; i < header.size(); ++i) t.column[header[i]] = i;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    for (const std::string& cell : SplitCsvLine(line)) row.push_back(std::stod(cell));
    if (row.size() != header.size()) {
      ADD_FAILURE() << "row with " << row.size() << " cells, header has " << header.size();
      continue;
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

const Table& Reference() {
  static const Table table = ReadTable(CsvPath());
  return table;
}

/// One row of the table, unpacked into the C++ types.
struct Case {
  Params p;
  State x;
  Input in;
  std::map<std::string, double> expected;
};

Case Unpack(const Table& t, const std::vector<double>& row) {
  const auto get = [&](const std::string& name) {
    const auto it = t.column.find(name);
    if (it == t.column.end()) throw std::runtime_error("reference CSV lacks column " + name);
    return row[it->second];
  };
  Case c;
  for (const ParamField& f : ParamFields()) c.p.*f.member = get(std::string(f.name));
  for (int i = 0; i < kStateSize; ++i) c.x[i] = get(std::string(kStateNames[i]));
  c.in = {get("tau1"), get("tau2")};
  for (const char* name : {"u_dot", "theta_ddot", "gamma_ddot", "E_kin", "E_pot", "N1", "N2", "Fx1",
                           "Fx2", "Fy_sum"}) {
    c.expected[name] = get(name);
  }
  return c;
}

/// Heading inertia about the vertical through the axle midpoint, the (theta, theta) element of
/// the mass matrix derived in kane_reference.py (--print):
///   2 I1w l^2/r_w^2 + 2 I2w + 2 m_w l^2 + (I_xx + m_ch h^2) sin^2(gamma) + I_zz cos^2(gamma).
double HeadingInertia(const Params& p, double gamma) {
  const double s = std::sin(gamma), c = std::cos(gamma);
  return 2 * (p.I1w + p.J_rotor) * p.l * p.l / (p.r_w * p.r_w) + 2 * p.I2w + 2 * p.m_w * p.l * p.l +
         (p.I_xx + p.m_ch * p.h * p.h) * s * s + p.I_zz * c * c;
}

/// Error scales, one per compared quantity.
///
/// A relative error |actual - expected| / |expected| is meaningless where the expected value is
/// (nearly) zero through cancellation of large terms, e.g. N1 when the roll moment balances the
/// weight, or E_pot with the chassis hanging down. Rounding errors are proportional to the
/// magnitudes of the terms that are summed, not to their sum, so each quantity is compared
/// relative to max(|expected|, scale) with scale = the sum of the magnitudes of the terms of
/// its equation (all terms as printed by kane_reference.py --print, sines and cosines bounded by
/// one where that simplifies, within a factor of a few). A tolerance of 1e-9 then leaves six
/// orders of magnitude above double rounding, yet any wrong or missing term of the model would
/// be an error of order one relative to this scale.
///
/// Accelerations solve M a = f; with |F| the term magnitudes of f, the first-order error bound
/// is eps |M^-1| (|F| + |M| |a|), so the scale is |M^-1| (|F| + |M| |a|), using the mass matrix
/// of the derivation: [[m_u, 0, m_ch h cos], [0, J_theta, 0], [m_ch h cos, 0, j_g]].
struct Scales {
  double u_dot, theta_ddot, gamma_ddot, E_kin, E_pot, Fx, Fy, N;
};

Scales CalcScales(const Case& k) {
  const Params& p = k.p;
  const State& x = k.x;
  const double s = std::abs(std::sin(x.gamma())), c = std::abs(std::cos(x.gamma()));
  const double u = std::abs(x.u()), td = std::abs(x.theta_dot()), gd = std::abs(x.gamma_dot());
  const double r = p.r_w, l = p.l, h = p.h, mh = p.m_ch * p.h;
  const double w1 = std::abs(x.u() - l * x.theta_dot()) / r;  // wheel spin rates (rolling)
  const double w2 = std::abs(x.u() + l * x.theta_dot()) / r;
  const double m_tot = p.m_ch + 2 * p.m_w;
  // All axle torque terms: motors and friction on the wheel-chassis relative rates.
  const double torques = std::abs(k.in.tau1) + std::abs(k.in.tau2) + p.b_axle * (w1 + w2 + 2 * gd);
  const double i_sum = p.I_xx + p.I_zz + mh * h;

  // Mass matrix of the derivation, and |M^-1| of its (u, gamma) block.
  const double m_u = m_tot + 2 * p.I1w / (r * r);
  const double j_g = p.I_yy + mh * h;
  const double b = mh * c;
  const double det = m_u * j_g - b * b;
  const double j_t = HeadingInertia(p, x.gamma());
  const double a_u = std::abs(k.expected.at("u_dot"));
  const double a_t = std::abs(k.expected.at("theta_ddot"));
  const double a_g = std::abs(k.expected.at("gamma_ddot"));

  // Term magnitudes of the forcing f, plus |M| |a|.
  const double f_u = torques / r + mh * s * (gd * gd + td * td) + m_u * a_u + b * a_g;
  const double f_t = (l / r) * torques + 2 * i_sum * s * c * td * gd + mh * s * td * u + j_t * a_t;
  const double f_g = torques + mh * p.g * s + i_sum * s * c * td * td + j_g * a_g + b * a_u;

  Scales sc{};
  sc.u_dot = (j_g * f_u + b * f_g) / det;
  sc.gamma_ddot = (m_u * f_g + b * f_u) / det;
  sc.theta_ddot = f_t / j_t;
  sc.E_kin = 0.5 * m_u * u * u + (p.I2w + p.m_w * l * l + p.I1w * l * l / (r * r)) * td * td +
             0.5 * i_sum * td * td + 0.5 * j_g * gd * gd + mh * c * gd * u;
  sc.E_pot = mh * p.g * (1 + c);
  // Forces: weight, chassis and wheel inertial forces, traction from the axle torques and the
  // wheels' spin inertia. Normal forces add the roll moment (about the floor under the axle
  // midpoint) divided by the lever l: chassis and wheel angular momentum rates, and the lateral
  // inertial forces at heights r_w + h and r_w.
  const double f_lin = m_tot * p.g + mh * (a_g + a_t + gd * gd + 2 * gd * td) + m_tot * u * td +
                       (torques + p.I1w * (a_u + l * a_t) / r) / r;
  const double roll = (p.I_xx + p.I_yy + p.I_zz + mh * (h + r)) * (a_t + gd * td) +
                      (p.m_ch * (h + r) + 2 * p.m_w * r + 2 * p.I1w / r) * u * td;
  sc.Fx = f_lin;
  sc.Fy = f_lin;
  sc.N = f_lin + roll / l;
  return sc;
}

TEST(KaneCrosscheck, ReferenceTableIsComplete) {
  const Table& t = Reference();
  ASSERT_GE(t.rows.size(), kMinRows)
      << "reference CSV " << CsvPath() << " missing or too short; run the kane_reference test";
  EXPECT_EQ(t.column.size(), ParamFields().size() + 9u + 2u + 10u);
  for (const auto& row : t.rows) {
    const Case k = Unpack(t, row);
    const std::vector<ParamError> errors = Validate(k.p);
    EXPECT_TRUE(errors.empty()) << errors.front().field << ": " << errors.front().message;
  }
}

TEST(KaneCrosscheck, ModelMatchesKaneDerivation) {
  const Table& t = Reference();
  ASSERT_GE(t.rows.size(), kMinRows)
      << "reference CSV " << CsvPath() << " missing or too short; run the kane_reference test";
  std::map<std::string, double> worst;
  std::size_t n = 0;
  for (const auto& row : t.rows) {
    const Case k = Unpack(t, row);
    const Scales sc = CalcScales(k);
    const AccelerationsT<double> a = CalcAccelerations(k.p, Variant::kModified, k.x, k.in);
    const EnergyT<double> e = CalcEnergy(k.p, k.x);
    const ContactForces f = CalcContactForces(k.p, Variant::kModified, k.x, k.in);
    const struct {
      const char* name;
      double actual, scale;
    } checks[] = {{"u_dot", a.u_dot, sc.u_dot},
                  {"theta_ddot", a.theta_ddot, sc.theta_ddot},
                  {"gamma_ddot", a.gamma_ddot, sc.gamma_ddot},
                  {"E_kin", e.kinetic, sc.E_kin},
                  {"E_pot", e.potential, sc.E_pot},
                  {"N1", f.N1, sc.N},
                  {"N2", f.N2, sc.N},
                  {"Fx1", f.Fx1, sc.Fx},
                  {"Fx2", f.Fx2, sc.Fx},
                  {"Fy_sum", f.Fy1 + f.Fy2, sc.Fy}};
    for (const auto& ch : checks) {
      const double expected = k.expected.at(ch.name);
      const double err = RelErr(ch.actual, expected, ch.scale);
      worst[ch.name] = std::max(worst[ch.name], err);
      EXPECT_LE(err, kRelTol) << ch.name << " in row " << n + 1 << ": C++ " << ch.actual
                              << ", Kane " << expected << ", scale " << ch.scale;
    }
    ++n;
  }
  RecordProperty("rows", static_cast<int>(n));
  for (const auto& [name, err] : worst) RecordProperty("worst_relative_error_" + name, Sci(err));
}

// The paper's conventional model (CM) lacks m_ch h sin(gamma) theta' u in the heading equation
// (14b); nothing else differs, so theta''_CM - theta''_MM = m_ch h sin(gamma) theta' u / J_theta.
TEST(KaneCrosscheck, ConventionalVariantDropsOnlyTheHeadingTerm) {
  const Table& t = Reference();
  ASSERT_GE(t.rows.size(), kMinRows)
      << "reference CSV " << CsvPath() << " missing or too short; run the kane_reference test";
  double worst = 0;
  for (const auto& row : t.rows) {
    const Case k = Unpack(t, row);
    const AccelerationsT<double> mm = CalcAccelerations(k.p, Variant::kModified, k.x, k.in);
    const AccelerationsT<double> cm = CalcAccelerations(k.p, Variant::kConventional, k.x, k.in);
    EXPECT_EQ(cm.u_dot, mm.u_dot);
    EXPECT_EQ(cm.gamma_ddot, mm.gamma_ddot);
    const double term = k.p.m_ch * k.p.h * std::sin(k.x.gamma()) * k.x.theta_dot() * k.x.u() /
                        HeadingInertia(k.p, k.x.gamma());
    // Both theta'' are rounded at the scale of the heading equation's terms.
    const double err = RelErr(cm.theta_ddot - mm.theta_ddot, term, CalcScales(k).theta_ddot);
    worst = std::max(worst, err);
    EXPECT_LE(err, 1e-13) << "theta''_CM " << cm.theta_ddot << ", theta''_MM " << mm.theta_ddot
                          << ", m_ch h sin(gamma) theta' u / J_theta " << term;
  }
  RecordProperty("worst_relative_error", Sci(worst));
}

}  // namespace
}  // namespace twip
