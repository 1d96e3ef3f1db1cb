// The plots of the plan report: convergence, clearance profiles, dexterity maps, robustness.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "format.h"
#include "plots.h"
#include "sections.h"
#include "svg.h"

namespace roboplace::report::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Heat map images have at most this many pixels a side (the drawing is 380 px).
constexpr int kMaxImageSide = 380;

}  // namespace

std::string ConvergenceSection(const PlanContext& ctx) {
  const planner::SolverRecord& solver = ctx.plan.solver;
  std::string h = "<section id=\"convergence\" class=\"page\"><h2>Convergence</h2>";
  std::vector<std::pair<double, double>> points;
  for (const auto& [evaluation, q] : solver.history) {
    if (std::isfinite(q)) points.emplace_back(static_cast<double>(evaluation), q);
  }
  if (points.empty()) {
    return h + NotComputed("the solver recorded no convergence history.") + "</section>";
  }
  std::stable_sort(points.begin(), points.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  double q_lo = kInf, q_hi = -kInf;
  for (const auto& p : points) {
    q_lo = std::min(q_lo, p.second);
    q_hi = std::max(q_hi, p.second);
  }
  const double x_end = std::max(points.back().first, static_cast<double>(solver.evaluations));
  const bool log = q_lo > 0.0 && q_hi / q_lo > 30.0;
  AxisSpec x{0.0, std::max(1.0, x_end), false, "cost evaluations"};
  AxisSpec y;
  y.log = log;
  y.label = log ? "best Q so far (log scale)" : "best Q so far";
  if (log) {
    y.min = std::pow(10.0, std::floor(std::log10(q_lo)));
    y.max = std::pow(10.0, std::ceil(std::log10(q_hi)));
  } else {
    std::tie(y.min, y.max) = PaddedRange(q_lo, q_hi);
  }
  svg::Builder b(760, 320);
  PlotFrame frame(&b, 70, 12, 670, 262, x, y, ctx.ids->Next("clip"));
  // Best-so-far is a staircase: it holds its value until the next improvement.
  std::vector<svg::Point> stairs;
  // Long histories are thinned to about two points per pixel column (the last one of a column
  // is kept, so the staircase still ends on each column's best value).
  const double px_per_eval = frame.width() / x.max;
  double last_px = -1.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const bool last = k + 1 == points.size();
    const double px = points[k].first * px_per_eval;
    if (!last && k > 0 && std::floor(px * 2) == std::floor(last_px * 2)) continue;
    if (!stairs.empty()) stairs.push_back(frame.Map(points[k].first, points[k - 1].second));
    stairs.push_back(frame.Map(points[k].first, points[k].second));
    last_px = px;
  }
  stairs.push_back(frame.Map(x_end, points.back().second));
  b.BeginClippedGroup(frame.clip_id());
  b.Polyline(stairs, svg::Style().Stroke("#0072B2").StrokeWidth(1.8).Fill("none"));
  b.EndGroup();
  const svg::Point end = frame.Map(x_end, points.back().second);
  b.Circle(end, 3.5, svg::Style().Fill("#0072B2"));
  b.Text({end.x - 6, end.y - 8}, "Q = " + Fixed(points.back().second, 4),
         svg::TextStyle().Size(11).Anchor("end").Bold().Class("lbl"));
  h += Figure(b.Finish("Convergence: best Q against cost evaluations"), b.width(),
              "Best objective found so far against the number of cost evaluations (" +
                  HtmlEscape(solver.name.empty() ? "solver" : solver.name) +
                  fmt::format(", {} start(s), {} evaluations in total", solver.starts,
                              solver.evaluations) +
                  (log ? "; logarithmic scale because Q spans more than a factor of 30, e.g. from "
                         "infeasible starts"
                       : "") +
                  ").") +
       "</section>";
  return h;
}

std::string ClearanceSection(const PlanContext& ctx) {
  const planner::Scene& scene = ctx.scene;
  std::string h = "<section id=\"clearance\"><h2>Clearance along each insertion</h2>";
  if (!ctx.plan.verification) {
    return h + NotComputed("verification was not run, so there is no clearance profile.") +
           "</section>";
  }
  const double margin_mm = scene.verification.clearance_margin * 1000.0;
  h += "<p class=\"note\">Smallest distance between any two bodies (robot links, tools, "
       "environment; allowed contacts excepted) at each sample of the insertion, against the "
       "depth from the entry. Dashed line: the required margin (" +
       Fixed(margin_mm, 1) + " mm); dot: the minimum.</p><div class=\"cards\">";
  for (size_t k = 0; k < scene.trajectories.size(); ++k) {
    const int i = static_cast<int>(k);
    const planner::Trajectory& t = scene.trajectories[k];
    const planner::TrajectoryCheck* check = ctx.Check(i);
    const double length_mm = (t.p_PG - t.p_PE).norm() * 1000.0;
    svg::Builder b(250, 178);
    std::vector<std::pair<double, double>> profile;  // (depth mm, clearance mm)
    if (check) {
      for (const auto& [s, c] : check->clearance_profile) {
        if (std::isfinite(s) && std::isfinite(c)) profile.emplace_back(s * length_mm, c * 1000.0);
      }
    }
    std::string title = t.name;
    if (check && std::isfinite(check->min_clearance.distance)) {
      title += " · min " + Mm(check->min_clearance.distance);
    }
    b.Text({4, 13}, title, svg::TextStyle().Size(11.5).Bold());
    if (check) {
      b.Text({246, 13}, check->ok ? "✓ pass" : "✗ fail",
             svg::TextStyle()
                 .Size(11)
                 .Anchor("end")
                 .Fill(check->ok ? kPassColour : kFailColour)
                 .Bold());
    }
    if (profile.empty()) {
      b.Rect(46, 22, 200, 118, svg::Style().Class("frame"));
      b.Text({146, 84}, check ? "no samples recorded" : "not verified",
             svg::TextStyle().Size(11).Anchor("middle").Fill("#666"));
    } else {
      double lo = margin_mm, hi = margin_mm;
      for (const auto& p : profile) {
        lo = std::min(lo, p.second);
        hi = std::max(hi, p.second);
      }
      lo = std::min(lo, 0.0);
      const auto [padded_lo, y1] = PaddedRange(lo, hi);
      const double y0 = lo < 0.0 ? padded_lo : 0.0;
      PlotFrame frame(&b, 46, 22, 200, 118, {0.0, std::max(length_mm, 1e-3), false, "depth (mm)"},
                      {y0, y1, false, "clearance (mm)"}, ctx.ids->Next("clip"));
      b.BeginClippedGroup(frame.clip_id());
      if (lo < 0.0) {
        b.Line(frame.Map(0.0, 0.0), frame.Map(length_mm, 0.0),
               svg::Style().Stroke("#333").StrokeWidth(1));
      }
      b.Line(frame.Map(0.0, margin_mm), frame.Map(std::max(length_mm, 1e-3), margin_mm),
             svg::Style().Stroke(kMarginColour).StrokeWidth(1.2).Dash("5 3"));
      // Keep the minimum of each half-pixel column when there are many samples.
      std::vector<svg::Point> line;
      double column = -1.0;
      for (const auto& p : profile) {
        const svg::Point q = frame.Map(p.first, p.second);
        const double c = std::floor(q.x * 2.0);
        if (!line.empty() && c == column && profile.size() > 400) {
          if (q.y > line.back().y) line.back() = q;
          continue;
        }
        line.push_back(q);
        column = c;
      }
      b.Polyline(line, svg::Style().Stroke("#0072B2").StrokeWidth(1.6).Fill("none"));
      if (check && !check->ok) {
        const double at = check->failure_s * length_mm;
        b.Line(frame.Map(at, y0), frame.Map(at, y1),
               svg::Style().Stroke(kFailColour).StrokeWidth(1.5));
      }
      b.EndGroup();
      const auto lowest =
          std::min_element(profile.begin(), profile.end(),
                           [](const auto& a, const auto& c) { return a.second < c.second; });
      b.Circle(frame.Map(lowest->first, lowest->second), 3, svg::Style().Fill("#111"));
    }
    std::string caption;
    if (check) {
      caption =
          HtmlEscape(check->min_clearance.body_a) + " – " + HtmlEscape(check->min_clearance.body_b);
      if (!check->ok) caption += "; fails: " + HtmlEscape(check->failure);
    }
    h += Figure(b.Finish("Clearance along " + t.name), b.width(), caption);
  }
  h += "</div></section>";
  return h;
}

std::string DexteritySection(const PlanContext& ctx) {
  std::string h = "<section id=\"dexterity\" class=\"page\"><h2>Dexterity maps</h2>";
  if (ctx.input.dexterity.empty()) {
    return h + NotComputed("no dexterity map was requested for this report.") + "</section>";
  }
  h += "<div class=\"views\">";
  for (const Heatmap& map : ctx.input.dexterity) {
    // Plain variables, not a structured binding: clang 14 (the fuzz build) cannot capture
    // bindings in the lambda below.
    const auto range = FiniteRange(map.values);
    const double v_lo = range.first, v_hi = range.second;
    const bool any = std::isfinite(v_lo);
    const bool log = any && v_lo > 0.0 && v_hi / v_lo > 20.0;
    auto normalized = [&](double v) {
      if (!any || v_hi <= v_lo) return 0.5;
      return log ? (std::log(v) - std::log(v_lo)) / (std::log(v_hi) - std::log(v_lo))
                 : (v - v_lo) / (v_hi - v_lo);
    };
    svg::Builder b(510, 450);
    const double gx0 = map.x0 - 0.5 * map.dx, gx1 = map.x0 + (map.nx - 0.5) * map.dx;
    const double gy0 = map.y0 - 0.5 * map.dy, gy1 = map.y0 + (map.ny - 0.5) * map.dy;
    // The grid, the patient and every base, so the map shows where it lies in the room.
    double ux0 = gx0, ux1 = gx1, uy0 = gy0, uy1 = gy1;
    auto include = [&](double x, double y) {
      if (!std::isfinite(x) || !std::isfinite(y)) return;
      ux0 = std::min(ux0, x - 0.06);
      ux1 = std::max(ux1, x + 0.06);
      uy0 = std::min(uy0, y - 0.06);
      uy1 = std::max(uy1, y + 0.06);
    };
    include(ctx.scene.X_WP.translation().x(), ctx.scene.X_WP.translation().y());
    for (const Vector2& xy : ctx.plan.placement.base_xy) include(xy.x(), xy.y());
    const svg::Viewport vp(ux0, ux1, uy0, uy1, 56, 26, 380, 380, true);
    PlotFrame frame(&b, vp.left(), vp.top(), vp.width(), vp.height(),
                    {vp.x_min(), vp.x_max(), false, "base x (m)"},
                    {vp.y_min(), vp.y_max(), false, "base y (m)"}, ctx.ids->Next("clip"));
    const svg::Point c0 = vp.Map(gx0, gy1), c1 = vp.Map(gx1, gy0);
    const std::string hatch = ctx.ids->Next("hatch");
    b.Raw("<defs><pattern id=\"" + hatch +
          "\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
          "patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" "
          "class=\"hatch\"/></pattern></defs>");
    b.Rect(c0.x, c0.y, c1.x - c0.x, c1.y - c0.y, svg::Style().Fill("url(#" + hatch + ")"));
    if (map.nx > 0 && map.ny > 0) {
      // One pixel per cell (nearest cell when the grid is finer than the drawing); index 0 is
      // transparent (infeasible, the hatch shows through), 1..255 the colour scale with
      // brighter = lower, so the best bases stand out.
      const int stride =
          std::max(1, (std::max(map.nx, map.ny) + kMaxImageSide - 1) / kMaxImageSide);
      const int w = (map.nx + stride - 1) / stride, hgt = (map.ny + stride - 1) / stride;
      std::vector<std::array<std::uint8_t, 3>> palette(256, {0, 0, 0});
      for (int k = 1; k < 256; ++k) palette[k] = Viridis(1.0 - (k - 1) / 254.0);
      std::vector<std::uint8_t> indices(static_cast<size_t>(w) * hgt, 0);
      for (int row = 0; row < hgt; ++row) {
        const int iy = std::max(0, map.ny - 1 - row * stride);  // image row 0 is the largest y
        for (int col = 0; col < w; ++col) {
          const int ix = col * stride;
          const double v = map.values[static_cast<size_t>(iy) * map.nx + ix];
          if (!std::isfinite(v)) continue;
          indices[static_cast<size_t>(row) * w + col] = static_cast<std::uint8_t>(
              1 + std::lround(254.0 * std::clamp(normalized(v), 0.0, 1.0)));
        }
      }
      // Cells left out by the stride widen the image slightly: keep it on the cell grid.
      const svg::Point i1 = vp.Map(gx0 + w * stride * map.dx, gy1 - hgt * stride * map.dy);
      b.Image(c0.x, c0.y, i1.x - c0.x, i1.y - c0.y, PaletteImageDataUri(w, hgt, indices, palette),
              "px");
    }
    // The patient, the other robots' bases and the planned base of this robot.
    const Vector3 p_WP = ctx.scene.X_WP.translation();
    const svg::Point pp = vp.Map(p_WP.x(), p_WP.y());
    b.Line({pp.x - 6, pp.y}, {pp.x + 6, pp.y}, svg::Style().Stroke("#000").StrokeWidth(1.5));
    b.Line({pp.x, pp.y - 6}, {pp.x, pp.y + 6}, svg::Style().Stroke("#000").StrokeWidth(1.5));
    b.Text({pp.x + 8, pp.y - 5}, "P", svg::TextStyle().Size(11).Bold().Class("lbl"));
    for (int r = 0; r < ctx.num_robots(); ++r) {
      if (r == map.robot) continue;
      const Vector2& xy = ctx.plan.placement.base_xy[r];
      const svg::Point q = vp.Map(xy.x(), xy.y());
      b.Rect(q.x - 5, q.y - 5, 10, 10,
             svg::Style().Fill(RobotColour(r)).Stroke("#fff").StrokeWidth(1.5));
      b.Text({q.x + 9, q.y + 4}, ctx.scene.robots[r].name + " (held)",
             svg::TextStyle().Size(10.5).Class("lbl"));
    }
    const svg::Point chosen = vp.Map(map.chosen.x(), map.chosen.y());
    b.Circle(chosen, 8, svg::Style().Fill("none").Stroke("#fff").StrokeWidth(4));
    b.Circle(chosen, 8, svg::Style().Fill("none").Stroke("#000").StrokeWidth(1.6));
    b.Line({chosen.x - 12, chosen.y}, {chosen.x + 12, chosen.y},
           svg::Style().Stroke("#000").StrokeWidth(1.2));
    b.Line({chosen.x, chosen.y - 12}, {chosen.x, chosen.y + 12},
           svg::Style().Stroke("#000").StrokeWidth(1.2));
    b.Text({chosen.x + 11, chosen.y - 10}, "planned",
           svg::TextStyle().Size(10.5).Bold().Class("lbl"));

    // Colour bar: low values (bright) at the top.
    const double bx = 462, by = vp.top(), bw = 14, bh = vp.height();
    const std::string gradient = ctx.ids->Next("grad");
    std::string stops;
    for (int k = 0; k <= 10; ++k) {
      stops += "<stop offset=\"" + svg::Num(k / 10.0, 1) + "\" stop-color=\"" +
               HexColour(Viridis(1.0 - k / 10.0)) + "\"/>";
    }
    b.Raw("<defs><linearGradient id=\"" + gradient + "\" x1=\"0\" y1=\"0\" x2=\"0\" y2=\"1\">" +
          stops + "</linearGradient></defs>");
    b.Rect(bx, by, bw, bh, svg::Style().Stroke("#777").Fill("url(#" + gradient + ")"));
    if (any) {
      const std::vector<double> ticks = log ? LogTicks(v_lo, v_hi) : NiceTicks(v_lo, v_hi, 6);
      const double spacing = ticks.size() > 1 ? ticks[1] - ticks[0] : std::max(1e-9, v_hi - v_lo);
      auto tick_at = [&](double v, const std::string& text) {
        const double y = by + bh * normalized(v);
        b.Line({bx + bw, y}, {bx + bw + 4, y}, svg::Style().Stroke("#555").StrokeWidth(1));
        b.Text({bx + bw + 6, y + 3.5}, text, svg::TextStyle().Size(9.5).Class("tick"));
      };
      for (const double t : ticks) tick_at(t, TickLabel(t, log ? t : spacing));
      if (ticks.empty()) tick_at(v_lo, Fixed(v_lo, 3));
    }
    b.Text({bx + bw / 2, by - 8}, "low", svg::TextStyle().Size(10).Anchor("middle").Class("tick"));
    b.Text({bx + bw / 2, by + bh + 14}, "high",
           svg::TextStyle().Size(10).Anchor("middle").Class("tick"));

    // Value at the planned base (nearest cell).
    std::string at_chosen = "—";
    if (map.dx > 0.0 && map.dy > 0.0) {
      const long ix = std::lround((map.chosen.x() - map.x0) / map.dx);
      const long iy = std::lround((map.chosen.y() - map.y0) / map.dy);
      if (ix >= 0 && iy >= 0 && ix < map.nx && iy < map.ny) {
        at_chosen = Fixed(map.values[static_cast<size_t>(iy) * map.nx + ix], 3);
      }
    }
    const std::string robot =
        map.robot >= 0 && map.robot < ctx.num_robots() ? ctx.scene.robots[map.robot].name : "?";
    h += Figure(
        b.Finish("Dexterity map: " + map.title + " over the base of " + robot), b.width(),
        "<b>" + HtmlEscape(map.title) + "</b> over the base position of " + HtmlEscape(robot) +
            fmt::format(" ({} × {} cells of ", map.nx, map.ny) + Mm(map.dx, 0) + " × " +
            Mm(map.dy, 0) + "). Brighter = lower value" +
            (log ? " (logarithmic colour scale)" : "") +
            "; hatched = no feasible solution. Range " +
            (any ? Fixed(v_lo, 3) + " … " + Fixed(v_hi, 3) : std::string("— (no feasible cell)")) +
            "; at the planned base " + at_chosen + ".");
  }
  h += "</div></section>";
  return h;
}

std::string RobustnessSection(const PlanContext& ctx) {
  std::string h = "<section id=\"robustness\"><h2>Robustness to registration error</h2>";
  const auto& v = ctx.plan.verification;
  if (!v || !v->robustness || v->robustness->samples <= 0) {
    return h + NotComputed("the plan was not re-checked under perturbed patient poses.") +
           "</section>";
  }
  const planner::RobustnessResult& rob = *v->robustness;
  const int passing = static_cast<int>(std::lround(rob.executable_fraction * rob.samples));
  h += "<p>With the patient moved by up to ±" + Fixed(rob.translation * 1000.0, 1) + " mm and ±" +
       Fixed(rob.rotation * 180.0 / std::numbers::pi, 1) + "° about each axis, <b>" +
       fmt::format("{} of {}", passing, rob.samples) + "</b> sampled patient poses (" +
       Percent(rob.executable_fraction) +
       ") keep every trajectory executable; the worst minimum clearance is " +
       Mm(rob.worst_min_clearance) + ".</p>";
  svg::Builder b(640, 40);
  const double w =
      600.0 *
      std::clamp(std::isfinite(rob.executable_fraction) ? rob.executable_fraction : 0.0, 0.0, 1.0);
  b.Rect(0, 6, 600, 22, svg::Style().Fill("#f4c7a8"));
  b.Rect(0, 6, w, 22, svg::Style().Fill(kPassColour));
  b.Rect(0, 6, 600, 22, svg::Style().Fill("none").Stroke("#555"));
  b.Text({w > 120 ? w - 6 : w + 6, 21}, Percent(rob.executable_fraction) + " executable",
         svg::TextStyle()
             .Size(11.5)
             .Anchor(w > 120 ? "end" : "start")
             .Fill(w > 120 ? "#fff" : "#000")
             .Bold());
  h += b.Finish("Fraction of perturbed patient poses that remain executable", "bar");
  h += "<table class=\"kv\"><tr><th>samples</th><td>" + std::to_string(rob.samples) +
       "</td></tr><tr><th>translation range</th><td>±" + Mm(rob.translation) +
       " per axis</td></tr><tr><th>rotation range</th><td>±" + Deg(rob.rotation) +
       " per axis</td></tr><tr><th>executable</th><td>" + Percent(rob.executable_fraction, 1) +
       "</td></tr><tr><th>worst minimum clearance</th><td>" + Mm(rob.worst_min_clearance) +
       "</td></tr><tr><th>worst failure</th><td>" +
       (rob.worst_failure.empty() ? std::string("none") : HtmlEscape(rob.worst_failure)) +
       "</td></tr></table></section>";
  return h;
}

}  // namespace roboplace::report::internal
