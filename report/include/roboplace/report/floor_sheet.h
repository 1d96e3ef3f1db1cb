// The floor set-up sheet of a plan: what the staff who push the carts need on paper.
//
// One A4 page (210 x 297 mm, portrait), an SVG in millimetres drawn to a stated scale (the
// smallest of 1:10, 1:20, 1:25, 1:50, 1:100, 1:200 at which the cell fits): a top view of the
// environment objects' footprints (table, head), each robot base's footprint circle
// (planner::FootprintRadius) with its centre, the base's x axis and yaw, and dimension lines of
// the base centre's x and y from the landmark the scene names (Scene::landmark; without one,
// the patient frame's origin on the floor), then a table of the same values and a scale bar to
// check the print. World x runs down the page and y to the right (seen from above). Numbers are
// in millimetres and degrees; the same plan gives the same bytes. Labels are placed clear of one
// another and of the drawn lines and outlines (each at the first free one of candidate spots
// around what it labels, with a leader line when that spot is not close by).
//
// Usage:
//   WriteFileAtomically("floor.svg", report::RenderFloorSheet(scene, plan, "plan.json"));
#pragma once

#include <string>

#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::report {

/// The point the sheet measures from: the scene's landmark, or the patient frame's origin on the
/// floor ("patient frame origin") when the scene names none.
planner::Landmark FloorLandmark(const planner::Scene& scene);

/// The sheet (a standalone SVG document). `plan_label` names the plan on it (e.g. its file name).
/// Throws std::invalid_argument when the plan's placement does not match the scene's robots.
std::string RenderFloorSheet(const planner::Scene& scene, const planner::PlanResult& plan,
                             const std::string& plan_label);

}  // namespace roboplace::report
