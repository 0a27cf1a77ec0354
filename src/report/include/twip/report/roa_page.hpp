// The region-of-attraction report of `twip roa`: the recovered initial pitch and pitch rate as
// an outline plot, the zero-rate edges and, with parameter uncertainty, the outlines of the
// cells recovered for every sample and for half of them; page model of page.hpp.
#pragma once

#include <filesystem>
#include <string>

#include "twip/report/page.hpp"
#include "twip/sweep/roa.hpp"

namespace twip::report {

/// The outline of a set of grid cells in the (gamma, gamma_dot) plane: for each pitch rate row
/// (ascending) with a selected cell, the largest selected pitch, then back along the smallest,
/// closed; rows without one break the line (NaN). x: pitch [rad], y: pitch rate [rad/s].
FigureSeries RoaOutline(const sweep::RoaResult& r, bool (*selected)(const sweep::RoaCell&),
                        std::string label, int colour, int dash = 0);

/// The page of a map; `command` is shown as how it was made.
Page RoaPage(const sweep::RoaResult& r, const sweep::RoaOptions& o, const std::string& source,
             const std::string& command);

/// The folder of a map, as `twip roa` writes it: roa.csv (sweep::RoaCsv), roa.json
/// (sweep::RoaJson) and report.html (RoaPage), each replaced atomically. Throws
/// std::runtime_error naming the file that cannot be written.
void WriteRoa(const std::filesystem::path& dir, const sweep::RoaResult& r,
              const sweep::RoaOptions& o, const std::string& source, const std::string& command);

}  // namespace twip::report
