// The reproductions of `twip reproduce`, one per paper (ghaffari2015.cpp, appendix_a.cpp), and
// the texts they read, embedded at build time by cmake/embed_text.py: the example scenarios they
// run and the papers' data files (apps/reproduce/data).
#pragma once

#include <filesystem>
#include <string_view>

#include "report_model.hpp"

namespace twip::reproduce {

namespace embedded {
extern const std::string_view kGhaffari2015Table6;  ///< examples/ghaffari2015_table6.toml
extern const std::string_view kGhaffari2015Smc;     ///< examples/ghaffari2015_smc.toml
extern const std::string_view kGhaffari2015Data;    ///< apps/reproduce/data/ghaffari2015.toml
extern const std::string_view kAppendixAData;       ///< apps/reproduce/data/appendix_a.toml
}  // namespace embedded

/// Runs the open and the closed loop of Ghaffari et al. (2015), writes the run folders into
/// `dir` (table6/..., smc/...) and returns the page of claims and figures.
Page Ghaffari2015(const std::filesystem::path& dir);

/// Compares the transfer functions (A45)-(A47) with twip's, writes `dir`/tf.json, bode.csv and
/// step.csv and returns the page of claims and figures.
Page AppendixA(const std::filesystem::path& dir);

}  // namespace twip::reproduce
