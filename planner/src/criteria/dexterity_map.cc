#include "roboplace/planner/dexterity_map.h"

#include <fmt/format.h>

#include <stdexcept>

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"

namespace roboplace::planner {

Vector2 DexterityMap::Cell(int ix, int iy) const {
  return Vector2(x_min + (x_max - x_min) * ix / (nx - 1), y_min + (y_max - y_min) * iy / (ny - 1));
}

DexterityMap ComputeDexterityMap(const Scene& scene, const Placement& placement,
                                 const DexterityMapOptions& options) {
  const int n = static_cast<int>(scene.robots.size());
  if (options.robot < 0 || options.robot >= n) {
    throw std::invalid_argument(
        fmt::format("dexterity map: robot index {} out of range [0, {})", options.robot, n));
  }
  if (options.nx < 2 || options.ny < 2) {
    throw std::invalid_argument(fmt::format(
        "dexterity map: grid {} x {} too small (at least 2 x 2)", options.nx, options.ny));
  }
  if (static_cast<int>(placement.base_xy.size()) != n ||
      static_cast<int>(placement.roll.size()) != n) {
    throw std::invalid_argument("dexterity map: the placement does not match the scene's robots");
  }
  DexterityMap map;
  map.robot = options.robot;
  map.nx = options.nx;
  map.ny = options.ny;
  map.value = options.value;
  if (options.x_min < options.x_max && options.y_min < options.y_max) {
    map.x_min = options.x_min, map.x_max = options.x_max;
    map.y_min = options.y_min, map.y_max = options.y_max;
  } else {
    const Bounds& b = scene.RobotBounds(options.robot);
    map.x_min = b.x_min, map.x_max = b.x_max, map.y_min = b.y_min, map.y_max = b.y_max;
  }
  // The objective the planner minimises: with the FCL clearance term when the scene weights it.
  const CostModel model(scene,
                        scene.weights.k_clearance > 0.0 ? MakeClearanceTerm(scene) : nullptr);
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<double> x = Pack(placement);
  map.values.resize(static_cast<size_t>(map.nx) * map.ny);
  map.feasible.resize(map.values.size());
  for (int iy = 0; iy < map.ny; ++iy) {
    for (int ix = 0; ix < map.nx; ++ix) {
      const Vector2 p = map.Cell(ix, iy);
      x[2 * options.robot] = p.x();
      x[2 * options.robot + 1] = p.y();
      const double Q = model.Evaluate(x.data(), workspace.get());
      const CostBreakdown& b = model.LastBreakdown(*workspace);
      const size_t k = static_cast<size_t>(iy) * map.nx + ix;
      map.feasible[k] = b.feasible;
      if (options.value == DexterityValue::kObjective) {
        map.values[k] = Q;
      } else {
        map.values[k] = b.feasible ? b.c[options.robot] : 0.0;
      }
      if (b.feasible && (!map.any_feasible || map.values[k] < map.best_value)) {
        map.any_feasible = true;
        map.best_value = map.values[k];
        map.best_xy = p;
      }
    }
  }
  return map;
}

}  // namespace roboplace::planner
