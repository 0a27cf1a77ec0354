// The report's C++ side: CSV parsing and its errors, decimation, escaping of the page.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/expect.hpp"
#include "twip/report/report.hpp"

namespace {

using twip::report::ParseCsv;
using twip::report::ReportError;

// The message of the error that reading `csv` as f.csv throws.
std::string CsvError(const std::string& csv) {
  const auto e = twip::test::ErrorOf<ReportError>([&] { ParseCsv(csv, "f.csv"); }, csv);
  return e ? e->what() : "";
}

TEST(Csv, ParsesHeaderUnitsAndRows) {
  const auto cols = ParseCsv("t[s],x[m],mu1[1]\n0,1.5,inf\n0.01,-2e-3,nan\n", "f.csv");
  ASSERT_EQ(cols.size(), 3u);
  EXPECT_EQ(cols[1].name, "x");
  EXPECT_EQ(cols[1].unit, "m");
  EXPECT_EQ(cols[0].values.size(), 2u);
  EXPECT_DOUBLE_EQ(cols[1].values[1], -2e-3);
  EXPECT_TRUE(std::isinf(cols[2].values[0]));
  EXPECT_TRUE(std::isnan(cols[2].values[1]));
}

TEST(Csv, ErrorsNameFileAndLine) {
  EXPECT_EQ(CsvError("t[s],x[m]\n0,1\n0.1\n"),
            "f.csv:3: expected 2 values (as in the header), found 1");
  EXPECT_EQ(CsvError("t[s],x[m]\n0,1\n0.1,abc\n"), "f.csv:3: column 2 (x): 'abc' is not a number");
  EXPECT_EQ(CsvError("x[m],t[s]\n1,0\n"),
            "f.csv:1: the first column must be the time t, found 'x'");
  EXPECT_EQ(CsvError("t[s],x[m],x[m]\n0,1,1\n"), "f.csv:1: column 'x' appears twice in the header");
  EXPECT_EQ(CsvError("t[s],x[m]\n"), "f.csv: no data rows after the header");
  EXPECT_EQ(CsvError(""), "f.csv: empty file (expected a header t[s],x[m],... and rows)");
  EXPECT_EQ(CsvError("t[s],x[m]\n1,0\n0.5,0\n"),
            "f.csv:3: time t = 0.5 is not finite or goes backwards");
}

TEST(Decimate, KeepsAllWhenSmall) {
  std::vector<double> v(100, 1.0);
  EXPECT_EQ(twip::report::MinMaxDecimate(v, 4000).size(), 100u);
}

TEST(Decimate, KeepsEndsAndEveryPeak) {
  const std::size_t n = 100001;
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::sin(0.01 * static_cast<double>(i));
  v[54321] = 7.0;  // a one-sample spike
  const auto idx = twip::report::MinMaxDecimate(v, 4000);
  EXPECT_LE(idx.size(), 4000u);
  EXPECT_GE(idx.size(), 3000u);
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), n - 1);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_NE(std::find(idx.begin(), idx.end(), 54321u), idx.end());
}

TEST(Page, EscapesStringsFromFiles) {
  EXPECT_EQ(twip::report::EscapeHtml("<b>&\"'"), "&lt;b&gt;&amp;&quot;&#39;");
  twip::report::Run run;
  run.dir = "d";
  run.label = "</script><b>x</b>";
  run.columns = ParseCsv("t[s],x[m]\n0,1\n1,2\n", "f.csv");
  run.summary = {{"scenario", {{"description", "</script><!-- & -->"}}}};
  const std::string html = twip::report::BuildReportHtml({run}, {.title = "<i>t</i>"});
  EXPECT_EQ(html.find("</script><b>"), std::string::npos);
  EXPECT_EQ(html.find("<!-- &"), std::string::npos);
  EXPECT_NE(html.find("<title>&lt;i&gt;t&lt;/i&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("\\u003c/script\\u003e\\u003cb\\u003ex"), std::string::npos);
}

TEST(Page, WriteReportIsAllOrNothing) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("twip-report-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "run");
  std::ofstream(dir / "run" / "timeseries.csv") << "t[s],x[m]\n0,1\n1,2\n";
  std::ofstream(dir / "run" / "summary.json") << "{\"scenario\": {\"name\": \"n\"}}";
  twip::report::WriteReport({dir / "run"}, dir / "out.html", {});
  EXPECT_TRUE(fs::file_size(dir / "out.html") > 1000);
  std::ofstream(dir / "run" / "timeseries.csv") << "oops";  // no longer a time series
  const auto size = fs::file_size(dir / "out.html");
  EXPECT_THROW(twip::report::WriteReport({dir / "run"}, dir / "out.html", {}), ReportError);
  EXPECT_EQ(fs::file_size(dir / "out.html"), size);
  EXPECT_THROW(twip::report::WriteReport({dir / "none"}, dir / "none.html", {}), ReportError);
  EXPECT_FALSE(fs::exists(dir / "none.html"));
  fs::remove_all(dir);
}

}  // namespace
