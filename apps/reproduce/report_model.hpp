// The reproductions are pages of the report (src/report): their blocks, tables, figures and runs
// are the report's page model, named here without the report:: prefix.
#pragma once

#include "twip/report/figures.hpp"
#include "twip/report/page.hpp"
#include "twip/report/report.hpp"

namespace twip::reproduce {
using namespace twip::report;  // NOLINT(google-build-using-namespace): one app, one page model
}  // namespace twip::reproduce
