// Tests of the SVG builder: byte-stable numbers, skipped non-finite elements, escaping, the
// viewport mapping and the convex hull.
#include "svg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace roboplace::report::svg {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(SvgNum, PrintsFixedPrecisionWithoutTrailingZerosOrNegativeZero) {
  EXPECT_EQ(Num(1.5, 2), "1.5");
  EXPECT_EQ(Num(2.0, 2), "2");
  EXPECT_EQ(Num(0.125, 2), "0.12");  // round half to even of the binary value 0.125
  EXPECT_EQ(Num(-0.0001, 2), "0");
  EXPECT_EQ(Num(-0.0, 1), "0");
  EXPECT_EQ(Num(-12.345, 1), "-12.3");
  EXPECT_EQ(Num(123456.0, 0), "123456");
  EXPECT_EQ(Num(1.0 / 3.0, 4), "0.3333");
}

TEST(SvgNum, PrintsZeroForNonFiniteValues) {
  EXPECT_EQ(Num(kNaN), "0");
  EXPECT_EQ(Num(kInf), "0");
  EXPECT_EQ(Num(-kInf), "0");
}

TEST(SvgBuilder, SkipsElementsWithNonFiniteCoordinates) {
  Builder b(100, 50);
  b.Line({0, 0}, {kNaN, 1}, {});
  b.Circle({kInf, 0}, 2, {});
  b.Rect(0, 0, kNaN, 1, {});
  const std::vector<Point> bad = {{0, 0}, {1, kNaN}};
  b.Polyline(bad, {});
  b.Polygon(bad, {});
  b.Text({kNaN, 0}, "x", {});
  b.Line({0, 0}, {10, 5}, {.stroke = "#000", .stroke_width = 1.25});
  EXPECT_EQ(b.skipped(), 6);
  const std::string svg = b.Finish("test");
  EXPECT_EQ(svg,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 100 50\" width=\"100\" "
            "height=\"50\" role=\"img\" aria-label=\"test\"><line x1=\"0\" y1=\"0\" x2=\"10\" "
            "y2=\"5\" stroke=\"#000\" stroke-width=\"1.25\"/></svg>");
}

TEST(SvgBuilder, EscapesTextTitlesAndLabels) {
  Builder b(10, 10);
  b.Text({1, 2}, "<a&b>", {.size = 10, .anchor = "middle"});
  b.Title("\"quoted\"");
  const std::string svg = b.Finish("x<y");
  EXPECT_NE(svg.find(">&lt;a&amp;b&gt;</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<title>&quot;quoted&quot;</title>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("aria-label=\"x&lt;y\""), std::string::npos) << svg;
}

TEST(SvgBuilder, ClosesOpenGroupsAndAcceptsOnlyDataImages) {
  Builder b(10, 10);
  b.BeginGroup({.css_class = "a"});
  b.BeginGroup();
  b.Image(0, 0, 10, 10, "https://example.com/x.png");
  b.Image(0, 0, 10, 10, "data:image/png;base64,AAAA");
  const std::string svg = b.Finish("g");
  EXPECT_EQ(svg.find("example.com"), std::string::npos);
  EXPECT_NE(svg.find("href=\"data:image/png;base64,AAAA\""), std::string::npos);
  EXPECT_NE(svg.find("</g></g></svg>"), std::string::npos);
}

TEST(SvgPathData, BreaksTheLineAtNonFinitePoints) {
  PathData p(1);
  p.MoveTo({0, 0}).LineTo({1, 1}).LineTo({kNaN, 2}).LineTo({3, 3}).LineTo({4, 4}).Close();
  EXPECT_EQ(p.str(), "M0 0L1 1 M3 3L4 4Z");
}

TEST(SvgViewport, MapsDataToTheDrawingWithYUpAndEqualScales) {
  const Viewport vp(0.0, 2.0, 0.0, 1.0, 10.0, 20.0, 200.0, 200.0, true);
  EXPECT_DOUBLE_EQ(vp.scale_x(), 100.0);
  EXPECT_DOUBLE_EQ(vp.scale_y(), 100.0);
  const Point lower_left = vp.Map(0.0, vp.y_min());
  EXPECT_DOUBLE_EQ(lower_left.x, 10.0);
  EXPECT_DOUBLE_EQ(lower_left.y, 220.0);
  const Point centre = vp.Map(1.0, 0.5);
  EXPECT_DOUBLE_EQ(centre.x, 110.0);
  EXPECT_DOUBLE_EQ(centre.y, 120.0);
  const Viewport stretched(0.0, 2.0, 0.0, 1.0, 0.0, 0.0, 200.0, 200.0, false);
  EXPECT_DOUBLE_EQ(stretched.scale_y(), 200.0);
  const Viewport degenerate(1.0, 1.0, kNaN, kNaN, 0.0, 0.0, 100.0, 100.0, true);
  EXPECT_TRUE(std::isfinite(degenerate.Map(1.0, 0.0).x));
}

TEST(SvgConvexHull, ReturnsTheCornersOfASquareWithInteriorAndNonFinitePointsDropped) {
  const std::vector<Point> hull =
      ConvexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {kNaN, 3}, {1, 1}});
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_DOUBLE_EQ(hull[0].x, 0.0);
  EXPECT_DOUBLE_EQ(hull[0].y, 0.0);
  EXPECT_DOUBLE_EQ(hull[1].x, 1.0);
  EXPECT_DOUBLE_EQ(hull[1].y, 0.0);
  EXPECT_DOUBLE_EQ(hull[2].x, 1.0);
  EXPECT_DOUBLE_EQ(hull[2].y, 1.0);
}

TEST(SvgSimplifyPolygon, DropsNearlyCollinearVerticesAndKeepsCorners) {
  const std::vector<Point> square = {{0, 0}, {0.5, 0.01}, {1, 0}, {1, 1}, {0.5, 1.2}, {0, 1}};
  const std::vector<Point> simple = SimplifyPolygon(square, 0.05);
  ASSERT_EQ(simple.size(), 5u);  // (0.5, 0.01) goes, the 0.2 bump stays
  EXPECT_DOUBLE_EQ(simple[1].x, 1.0);
  EXPECT_DOUBLE_EQ(simple[3].y, 1.2);
  const std::vector<Point> triangle = {{0, 0}, {1, 0}, {0.5, 1e-9}};
  EXPECT_EQ(SimplifyPolygon(triangle, 0.1).size(), 3u);
}

TEST(SvgEscape, ReplacesControlCharacters) {
  EXPECT_EQ(Escape("a\x01"
                   "b\x7f"),
            "a&#xFFFD;b&#xFFFD;");
  EXPECT_EQ(Escape("'&'"), "&#39;&amp;&#39;");
}

}  // namespace
}  // namespace roboplace::report::svg
