// Text, JSON and CSV forms of linear models: what `twip linearize`, `tf`, `bode`, `step` print.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "twip/linear/state_space.hpp"

namespace twip::io {

/// One input -> output channel of a system, by index.
struct Channel {
  int input;
  int output;
};

/// A, B, C, D with row and column names and units, poles, and the controllability and
/// observability ranks.
std::string FormatStateSpace(const linear::StateSpace& sys);
nlohmann::json StateSpaceJson(const linear::StateSpace& sys);

/// Each channel's transfer function as the appendix prints it (minimal realisation of the
/// channel, monic denominator, 4 significant digits), with its poles, zeros and DC gain.
std::string FormatTransferFunctions(const linear::StateSpace& sys,
                                    std::span<const Channel> channels);
nlohmann::json TransferFunctionsJson(const linear::StateSpace& sys,
                                     std::span<const Channel> channels);

/// CSV: omega[rad/s], then per channel "|G|[dB]" and "arg G[deg]" columns.
std::string FormatBodeCsv(const linear::StateSpace& sys, std::span<const Channel> channels,
                          std::span<const double> omega);

/// CSV: t[s], then per channel the output's unit-step response (one step per input, others 0),
/// or with `impulse` its unit-impulse response.
std::string FormatStepCsv(const linear::StateSpace& sys, std::span<const Channel> channels,
                          double t_end, double dt, bool impulse = false);

}  // namespace twip::io
