// The static figures (SVG writer, ticks, the group rule and the other display rules the page
// reads, the standard plots of a report), and the reproductions' verdict rules and paper data.
#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "reproduce/claims.hpp"
#include "reproduce/reproduce.hpp"
#include "twip/report/figures.hpp"
#include "twip/report/roa_page.hpp"
#include "twip/sim/simulate.hpp"

#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace {

using namespace twip::report;
using namespace twip::reproduce;

struct Point {
  double x, y;
};

// The points of every <polyline> in the SVG, in order.
std::vector<std::vector<Point>> Polylines(const std::string& svg) {
  std::vector<std::vector<Point>> out;
  // (std::regex recurses per character: no good for long attribute values.)
  for (std::size_t p = svg.find("<polyline "); p != std::string::npos;
       p = svg.find("<polyline ", p + 1)) {
    const std::size_t a = svg.find("points=\"", p) + 8;
    const std::string s = svg.substr(a, svg.find('"', a) - a);
    std::vector<Point> pts;
    std::size_t pos = 0;
    while (pos < s.size()) {
      std::size_t end = s.find(' ', pos);
      if (end == std::string::npos) end = s.size();
      const std::string pair = s.substr(pos, end - pos);
      const std::size_t comma = pair.find(',');
      pts.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
      pos = end + 1;
    }
    out.push_back(pts);
  }
  return out;
}

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Ticks, OneTwoFiveSteps) {
  double step = 0;
  EXPECT_EQ(NiceTicks(0, 10, 5, &step), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_DOUBLE_EQ(step, 2);
  const auto t = NiceTicks(-0.33, 0.71, 5, &step);
  EXPECT_DOUBLE_EQ(step, 0.2);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t.front(), -0.2);
  EXPECT_EQ(t[1], 0.0);
  EXPECT_FALSE(std::signbit(t[1]));  // no "-0"
  EXPECT_NEAR(t.back(), 0.6, 1e-15);
  EXPECT_EQ(NiceTicks(3, 3, 5).size(), 1u);
  EXPECT_TRUE(NiceTicks(1, 0, 5).empty());
  EXPECT_TRUE(NiceTicks(0, INFINITY, 5).empty());
}

TEST(Ticks, Labels) {
  EXPECT_EQ(TickLabel(0.25, 0.05), "0.25");
  EXPECT_EQ(TickLabel(-3, 1), "-3");
  EXPECT_EQ(TickLabel(10, 2.5), "10.0");
  EXPECT_EQ(TickLabel(-1e-17, 0.2), "0");
  EXPECT_EQ(TickLabel(2e-6, 1e-6), "2e-06");
  EXPECT_EQ(TickLabel(3e6, 1e6), "3e+06");
}

TEST(Svg, MapsDataToThePlotArea) {
  Figure f{
      .id = "a", .title = "T", .x_label = "x [m]", .y_label = "y [m]", .kind = FigureKind::kLine};
  f.series.push_back({.label = "s", .x = {0, 1, 2}, .y = {0, 1, 4}});
  const std::string svg = FigureSvg(f, {.width = 600, .height = 400});
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("width=\"600\" height=\"400\""), std::string::npos);
  const auto lines = Polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 3u);
  // x: exactly the data range (no margin on a line plot): from the left edge to the right edge.
  EXPECT_DOUBLE_EQ(lines[0][0].x, 74);
  EXPECT_DOUBLE_EQ(lines[0][2].x, 600 - 22);
  EXPECT_NEAR(lines[0][1].x, (74 + 578) / 2.0, 0.01);
  // y: up is smaller; the three points are in order and y = x^2 is convex.
  EXPECT_GT(lines[0][0].y, lines[0][1].y);
  EXPECT_GT(lines[0][1].y, lines[0][2].y);
  EXPECT_LT((lines[0][0].y + lines[0][2].y) / 2,
            lines[0][1].y);  // the chord is above the convex curve
  EXPECT_EQ(Count(svg, "<text"), Count(svg, "</text>"));
  EXPECT_EQ(Count(svg, "<g"), Count(svg, "</g>"));
}

TEST(Svg, NonFiniteBreaksTheLineAndTextIsEscaped) {
  Figure f{.id = "b",
           .title = "</title><b>x</b> & 'y'",
           .x_label = "t",
           .y_label = "v",
           .kind = FigureKind::kTime};
  f.series.push_back({.label = "a<b", .x = {0, 1, 2, 3, 4}, .y = {1, 2, NAN, 3, 4}});
  f.series.push_back({.label = "empty", .x = {}, .y = {}});
  const std::string svg = FigureSvg(f);
  EXPECT_EQ(Polylines(svg).size(),
            2u);  // two pieces of the first series, nothing for the empty one
  EXPECT_EQ(svg.find("<b>"), std::string::npos);
  EXPECT_NE(svg.find("&lt;/title&gt;&lt;b&gt;x&lt;/b&gt; &amp; &#39;y&#39;"), std::string::npos);
  EXPECT_NE(svg.find(">a&lt;b</text>"), std::string::npos);
  EXPECT_NE(svg.find(">empty</text>"), std::string::npos);  // still in the legend
}

TEST(Svg, EqualAxesHaveTheSameScale) {
  Figure f{.id = "c",
           .title = "path",
           .x_label = "x",
           .y_label = "y",
           .kind = FigureKind::kXY,
           .equal_axes = true};
  f.series.push_back({.label = "p", .x = {0, 10, 0}, .y = {0, 0, 1}});
  const auto l = Polylines(FigureSvg(f));
  ASSERT_EQ(l.size(), 1u);
  ASSERT_EQ(l[0].size(), 3u);
  const double per_m_x = (l[0][1].x - l[0][0].x) / 10, per_m_y = l[0][0].y - l[0][2].y;
  EXPECT_NEAR(per_m_x, per_m_y, 0.02);
}

TEST(Svg, LogAxisHasDecadesAndSkipsNonPositiveX) {
  Figure f{.id = "d",
           .title = "bode",
           .x_label = "w",
           .y_label = "dB",
           .kind = FigureKind::kLine,
           .log_x = true};
  f.series.push_back(
      {.label = "G", .x = {0, 0.01, 0.1, 1, 10, 100, 1000}, .y = {9, 1, 2, 3, 4, 5, 6}});
  const std::string svg = FigureSvg(f);
  for (const char* d :
       {">0.01</text>", ">0.1</text>", ">1</text>", ">10</text>", ">100</text>", ">1000</text>"})
    EXPECT_NE(svg.find(d), std::string::npos) << d;
  const auto l = Polylines(svg);
  ASSERT_EQ(l.size(), 1u);  // x = 0 is left out (a gap)
  ASSERT_EQ(l[0].size(), 6u);
  EXPECT_DOUBLE_EQ(l[0][0].x, 74);
  // Equal spacing per decade.
  EXPECT_NEAR(l[0][1].x - l[0][0].x, l[0][5].x - l[0][4].x, 0.02);
  Figure bad = f;
  bad.series[0].x = {0, -1};
  bad.series[0].y = {1, 2};
  EXPECT_THROW(FigureSvg(bad), std::invalid_argument);
}

TEST(Svg, SkipsPointsWithinAPixelButKeepsTheEnds) {
  Figure f{.id = "e", .title = "dense", .x_label = "t", .y_label = "v", .kind = FigureKind::kTime};
  FigureSeries s{.label = "s"};
  for (int i = 0; i <= 100000; ++i) {
    s.x.push_back(i * 1e-3);
    s.y.push_back(std::sin(i * 1e-3));
  }
  f.series.push_back(s);
  const auto l = Polylines(FigureSvg(f));
  ASSERT_EQ(l.size(), 1u);
  EXPECT_LT(l[0].size(), 3000u);
  EXPECT_DOUBLE_EQ(l[0].front().x, 74);
  EXPECT_DOUBLE_EQ(l[0].back().x, 720 - 22);
}

TEST(Groups, TheRuleOfThePageAndTheFigures) {
  EXPECT_EQ(GroupOf("gamma_est"), "pitch");
  EXPECT_EQ(GroupOf("x_dot_ref"), "speed");
  EXPECT_EQ(GroupOf("theta_meas"), "heading");
  EXPECT_EQ(GroupOf("foo"), "other");
  EXPECT_EQ(GroupOf("foo_est"), "other");
  EXPECT_EQ(GroupOf("E_total"), "energy");
  EXPECT_EQ(GroupOf("x"), "position");
  EXPECT_EQ(GroupOf("gamma_wrapped"), "pitch");
  EXPECT_EQ(GroupOf("phi2_dot"), "wheels");
  EXPECT_EQ(GroupOf("V1"), "inputs");
  EXPECT_EQ(GroupOf("omega_m2"), "motors");
  EXPECT_EQ(GroupOf("F_x1"), "forces");
  EXPECT_EQ(GroupOf("mu2"), "forces");
  EXPECT_EQ(GroupOf("x_c2"), "contacts");
  EXPECT_EQ(GroupOf("theta_dot_err"), "heading");
  EXPECT_EQ(GroupOf("gamma_ref2"), "pitch");
  EXPECT_EQ(GroupTitle("pitch"), "Pitch γ, γ̇");
  EXPECT_EQ(GroupTitle("other"), "Other signals");
  EXPECT_EQ(GroupKeys().size(), 11u);
  // The closed loop's columns.
  EXPECT_EQ(GroupOf("cmd1"), "inputs");
  EXPECT_EQ(GroupOf("applied2"), "inputs");
  EXPECT_EQ(GroupOf("enc1_meas"), "wheels");
  EXPECT_EQ(GroupOf("xi"), "position");
  EXPECT_EQ(GroupOf("xi_ref"), "position");
  EXPECT_EQ(GroupOf("cross_track"), "position");
  EXPECT_EQ(GroupOf("gyro_y_meas"), "pitch");
  EXPECT_EQ(GroupOf("accel_pitch_meas"), "pitch");
  EXPECT_EQ(GroupOf("u_ref"), "speed");
  EXPECT_EQ(GroupOf("E_drawn"), "energy");
  // No rule for names twip does not write: u_cmd1 and an _sp suffix are not inputs.
  EXPECT_EQ(GroupOf("u_cmd1"), "other");
  EXPECT_EQ(GroupOf("gamma_sp"), "other");
}

TEST(Groups, EverySignalTwipWritesHasOne) {
  for (const twip::sim::Signal& s : twip::sim::Signals(true, true))
    if (s.name != "t") {
      EXPECT_NE(GroupOf(s.name), "other") << s.name;
    }
}

TEST(DisplayRules, ThePageReadsThemFromItsData) {
  const nlohmann::json j = DisplayRulesJson();
  ASSERT_EQ(j["groups"].size(), GroupKeys().size());
  EXPECT_EQ(j["groups"][2]["key"], "pitch");
  EXPECT_EQ(j["groups"][2]["title"], "Pitch γ, γ̇");
  EXPECT_EQ(j["groups"].back()["key"], "other");
  ASSERT_EQ(j["phase_pairs"].size(), 5u);
  EXPECT_EQ(j["phase_pairs"][0]["id"], "path");
  EXPECT_EQ(j["phase_pairs"][0]["x"], "x");
  EXPECT_EQ(j["phase_pairs"][0]["y"], "y");
  EXPECT_TRUE(j["phase_pairs"][0]["equal_axes"]);
  EXPECT_EQ(j["phase_pairs"][4]["y"], "gamma_dot");
  EXPECT_FALSE(j["phase_pairs"][4]["equal_axes"]);
  EXPECT_EQ(j["palette"]["runs"].size(), Palette().size());
  EXPECT_EQ(j["palette"]["runs"][1], "#d62728");
  EXPECT_EQ(j["palette"]["signals"].size(), 10u);
  EXPECT_EQ(j["palette"]["dashes"][0], "");
  EXPECT_EQ(j["palette"]["dashes"][1], "7,4");
}

TEST(DisplayRules, ReportDataCarriesTheGroupsAndTheSchemaVersion) {
  twip::report::Run a;
  a.label = "A";
  a.columns = {{"t", "s", {0, 1}}, {"gamma_est", "rad", {0, 1}}, {"cmd1", "N*m", {1, 1}}};
  const nlohmann::json d = ReportData({a}, {});
  EXPECT_EQ(d["schema_version"], kPageSchemaVersion);
  EXPECT_EQ(d["runs"][0]["columns"][0]["group"], "pitch");
  EXPECT_EQ(d["runs"][0]["columns"][1]["group"], "inputs");
  EXPECT_EQ(d["phase_pairs"], DisplayRulesJson()["phase_pairs"]);
}

TEST(RunFigures, ThePlotsOfTheReport) {
  twip::report::Run a;
  a.label = "A";
  a.columns = {{"t", "s", {0, 1, 2}},         {"x", "m", {0, 1, 2}},
               {"y", "m", {0, 1, 0}},         {"x_dot", "m/s", {1, 1, 1}},
               {"gamma", "rad", {0, .1, .2}}, {"gamma_dot", "rad/s", {0, 1, 2}},
               {"E_total", "J", {1, 1, 1}},   {"foo", "1", {1, 2, 3}}};
  twip::report::Run b = a;
  b.label = "B";
  std::vector<std::string> ids;
  const auto figs = RunFigures({a, b});
  for (const Figure& f : figs) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"path", "phase-x", "phase-gamma", "energy-total",
                                           "group-position", "group-pitch-rad", "group-pitch-rad_s",
                                           "group-speed", "group-energy", "group-other"}));
  EXPECT_EQ(figs[0].series.size(), 2u);
  EXPECT_TRUE(figs[0].equal_axes);
  EXPECT_EQ(figs[0].series[1].colour, 1);  // several runs: colour by run
  EXPECT_EQ(figs[4].series.size(), 4u);    // x, y of two runs
  EXPECT_EQ(figs[4].series[2].dash, 1);    // ... y dashed
  EXPECT_EQ(figs[4].series[2].label, "y [m] · A");
  for (const Figure& f : figs) EXPECT_NO_THROW(FigureSvg(f));
}

TEST(FigureJson, DecimatesAndRecordsCounts) {
  Figure f{.id = "j", .title = "t", .x_label = "t", .y_label = "v", .kind = FigureKind::kTime};
  FigureSeries s{.label = "s", .run = 3};
  for (int i = 0; i < 10001; ++i) {
    s.x.push_back(i);
    s.y.push_back(i % 7);
  }
  f.series.push_back(s);
  const auto j = FigureJson(f, 4000);
  EXPECT_EQ(j["kind"], "time");
  EXPECT_EQ(j["series"][0]["n_full"], 10001);
  EXPECT_LE(j["series"][0]["n_shown"].get<int>(), 4000);
  EXPECT_EQ(j["series"][0]["x"].size(), j["series"][0]["n_shown"].get<std::size_t>());
  EXPECT_EQ(j["series"][0]["run"], 3);
}

TEST(Verdict, MatchesPrintedDigits) {
  EXPECT_TRUE(MatchesPrinted(2.963e4, 29628.669));
  EXPECT_TRUE(MatchesPrinted(-3.423e4, -34228.494));
  EXPECT_TRUE(MatchesPrinted(4402, 4402.1168));
  EXPECT_TRUE(MatchesPrinted(2955, 2955.0));
  EXPECT_FALSE(MatchesPrinted(473.8, 473.99998));
  EXPECT_FALSE(MatchesPrinted(474.2, 473.99998));
  EXPECT_TRUE(MatchesPrinted(474.0, 473.99998));
  EXPECT_TRUE(MatchesPrinted(0, 0));
  EXPECT_FALSE(MatchesPrinted(0, 1e-12));
  EXPECT_FALSE(MatchesPrinted(1, NAN));
}

TEST(PaperData, PrintedNumbersAndKeys) {
  EXPECT_EQ(PrintedNumber("\u22123.423e4"), -3.423e4);  // the print's minus sign
  EXPECT_EQ(PrintedNumber("-7.894e-11"), -7.894e-11);
  EXPECT_EQ(PrintedNumber("473.8"), 473.8);
  EXPECT_EQ(PrintedNumber("0"), 0.0);
  EXPECT_THROW(PrintedNumber("4.7x"), ReportError);
  const PaperData d(
      "[page]\ntitle = \"T\"\nsource = \"S\"\ntext = \"X\"\n"
      "[claims.c]\nclaim = \"it holds\"\npaper = \"Fig. 1\"\nlimit = 2\n"
      "[[tf]]\nnum = [\"1\", \"\u22122\"]\n",
      "d.toml");
  EXPECT_EQ(d.Tolerance("c", "limit"), 2.0);  // an integer reads as a number
  EXPECT_EQ(d.Size("tf"), 1u);
  EXPECT_EQ(d.Texts("tf[0].num"), (std::vector<std::string>{"1", "\u22122"}));
  const Claim c = d.Judged("c", "measured", kDiffers, "why");
  EXPECT_EQ(c.claim, "it holds");
  EXPECT_EQ(c.paper, "Fig. 1");
  EXPECT_EQ(c.verdict, kDiffers);
  const Page page = d.NewPage("p");
  EXPECT_EQ(page.command, "twip reproduce p");
  EXPECT_EQ(page.title, "T");
  try {
    d.Number("claims.c.nosuch");
    ADD_FAILURE() << "no exception";
  } catch (const ReportError& e) {
    EXPECT_STREQ(e.what(), "d.toml: no key 'claims.c.nosuch'");
  }
  EXPECT_THROW(d.Number("claims.c.claim"), ReportError);  // a string, not a number
  EXPECT_THROW(PaperData("x = ", "bad.toml"), ReportError);
}

TEST(Verdict, CountsEveryTableWithAVerdictColumn) {
  Page page;
  Block b;
  b.tables.push_back(ClaimsTable("t", {{"a", "p", "m", kReproduced, ""},
                                       {"b", "p", "m", kDiffers, ""},
                                       {"c", "p", "m", kNotReproduced, ""},
                                       {"d", "p", "m", kReproduced, ""}}));
  b.tables.push_back({"values", {"x"}, {{"reproduced"}}, -1});  // no verdict column
  page.experiments.push_back({.blocks = {b}});
  EXPECT_EQ(CountVerdicts(page), (std::array<int, 3>{2, 1, 1}));
  EXPECT_EQ(Verdict(true), kReproduced);
  EXPECT_EQ(Verdict(false), kNotReproduced);
  EXPECT_EQ(Verdict(false, kDiffers), kDiffers);
}

TEST(Reproduce, UnknownNameIsAnError) {
  EXPECT_THROW(Reproduce("nosuch", {}), ReportError);
  EXPECT_EQ(DefaultReproductionDir("appendix-a"),
            std::filesystem::path("results/reproduce-appendix-a"));
}

// PNG output: librsvg renders at twice the SVG's size; the pixels are read back with cairo (an
// independent PNG decoder) where the document paints known colours.
TEST(Png, RendersTheSvgAtTwiceItsSize) {
  const std::string svg =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"40\" height=\"20\">"
      "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>"
      "<rect x=\"20\" y=\"0\" width=\"20\" height=\"20\" fill=\"#ff0000\"/></svg>";
  const std::string png = SvgToPng(svg, 2.0);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  struct Reader {
    const std::string* data;
    std::size_t pos = 0;
  } reader{&png};
  cairo_surface_t* img = cairo_image_surface_create_from_png_stream(
      [](void* closure, unsigned char* out, unsigned int length) {
        auto* r = static_cast<Reader*>(closure);
        if (r->pos + length > r->data->size()) return CAIRO_STATUS_READ_ERROR;
        std::memcpy(out, r->data->data() + r->pos, length);
        r->pos += length;
        return CAIRO_STATUS_SUCCESS;
      },
      &reader);
  ASSERT_EQ(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(img), 80);
  EXPECT_EQ(cairo_image_surface_get_height(img), 40);
  const unsigned char* px = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  const auto argb = [&](int x, int y) {
    return *reinterpret_cast<const std::uint32_t*>(px + y * stride + 4 * x);
  };
  EXPECT_EQ(argb(10, 20), 0xffffffffu);  // white half
  EXPECT_EQ(argb(70, 20), 0xffff0000u);  // red half
  cairo_surface_destroy(img);
  EXPECT_THROW(SvgToPng("not an svg"), std::runtime_error);
}

}  // namespace

// The region-of-attraction outline of a known set: on a 9 x 7 grid the cells with
// |gamma| + 0.1 |gamma_dot| <= 0.5 (a diamond). Per rate row the outline must pass through the
// largest and the smallest selected pitch of that row, which for this set are known in closed form.
TEST(RoaOutline, TracesTheOutermostCellsOfEachRow) {
  twip::sweep::RoaResult r;
  const double gammas[] = {-0.8, -0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6, 0.8};
  const double rates[] = {-3, -2, -1, 0, 1, 2, 3};
  for (double g : gammas)
    for (double d : rates)
      r.cells.push_back({g, d, std::abs(g) + 0.1 * std::abs(d) <= 0.5 + 1e-12, 0, 0});
  const twip::report::FigureSeries s = twip::report::RoaOutline(
      r, [](const twip::sweep::RoaCell& c) { return c.recovered; }, "recovered", 0);
  // One closed outline over all 7 rows: 7 up, 7 back, the closing point, the NaN break.
  ASSERT_EQ(s.x.size(), 16u);
  for (int j = 0; j < 7; ++j) {
    // Largest gamma on the grid with gamma <= 0.5 - 0.1 |rate| (grid step 0.2).
    const double edge = std::floor((0.5 - 0.1 * std::abs(rates[j])) / 0.2 + 1e-9) * 0.2;
    EXPECT_NEAR(s.x[static_cast<std::size_t>(j)], edge, 1e-12) << "row " << j;
    EXPECT_EQ(s.y[static_cast<std::size_t>(j)], rates[j]);
    EXPECT_NEAR(s.x[static_cast<std::size_t>(13 - j)], -edge, 1e-12) << "row " << j;
  }
  EXPECT_EQ(s.x[14], s.x[0]);  // closed
  EXPECT_TRUE(std::isnan(s.x[15]));
  // A row without a selected cell splits the outline in two.
  for (auto& c : r.cells)
    if (c.gamma_dot == 0) c.recovered = false;
  const twip::report::FigureSeries split = twip::report::RoaOutline(
      r, [](const twip::sweep::RoaCell& c) { return c.recovered; }, "recovered", 0);
  EXPECT_EQ(split.x.size(), 2u * (3 + 3 + 1 + 1));
}
