// The rolls eliminated: every robot-trajectory pair at every grid roll in a table, and the best
// combination of rolls per trajectory from it (CostModel::SelectGridRolls).
#include "criteria/cost_model.h"
#include "roboplace/planner/cost.h"

namespace roboplace::planner {

double CostModel::TablePenalty(int trajectory, double limit, const ClearancePairs& pairs,
                               Workspace* ws, bool* contact) const {
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene_->trajectories.size());
  int count = 0;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < T; ++i) {
      if (trajectory >= 0 && i != trajectory) continue;
      FillTableSolutions(r * T + i, ws->digits[r], ws, &count);
    }
  }
  return SolutionsPenalty(count, limit, pairs, ws, contact);
}

void CostModel::FillTableSolutions(int slot_index, int k, Workspace* ws, int* count) const {
  const SlotModel& slot = slots_[slot_index];
  const size_t first = static_cast<size_t>(slot_index * ws->table_grid + k) * ws->max_points;
  for (size_t j = 0; j < slot.s.size(); ++j) {
    PoseSolution& solution = ws->solutions[(*count)++];
    solution.robot = slot.robot;
    solution.trajectory = slot.trajectory;
    solution.s = slot.s[j];
    solution.q = ws->table_q[first + j];
  }
}

double CostModel::SolutionsPenalty(int count, double limit, const ClearancePairs& pairs,
                                   Workspace* ws, bool* contact) const {
  ClearanceQuery query{scene_, ws->X_WB.data(), ws->solutions.data(), count, limit, pairs, contact};
  const double penalty = clearance_->Penalty(query, ws->clearance_scratch.get());
  return penalty >= 0.0 ? penalty : 0.0;  // NaN or negative: the term is off for this call.
}

double CostModel::SelectGridRolls(double* x, int grid, Workspace* ws) const {
  const Scene& scene = *scene_;
  const Weights& w = scene.weights;
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene.trajectories.size());
  const int S = static_cast<int>(slots_.size());
  const int P = ws->max_points;
  const bool per_robot = scene.options.roll == RollMode::kPerRobot;
  const bool clearance = clearance_ && w.k_clearance > 0.0;
  if (grid < 1 || T == 0) return Evaluate(x, ws);
  if (ws->table_grid != grid) {
    ws->table.resize(static_cast<size_t>(S) * grid);
    ws->table_q.resize(static_cast<size_t>(S) * grid * P);
    ws->robot_c.resize(static_cast<size_t>(n) * grid);
    ws->robot_phi.resize(static_cast<size_t>(n) * grid);
    ws->robot_violation.resize(static_cast<size_t>(n) * grid);
    ws->robot_failures.resize(static_cast<size_t>(n) * grid);
    ws->robot_own.resize(static_cast<size_t>(n) * grid);
    ws->table_grid = grid;
    ws->table_base.assign(S, {kNaN, kNaN});
  }
  auto grid_roll = [grid](int k) { return -kPi + 2.0 * kPi * k / grid; };

  // The table: each pair at each grid roll.
  PlaceBases(x, ws);
  int base_failures = 0;
  const double base_violation = FootprintViolation(ws, &base_failures);
  for (int slot_index = 0; slot_index < S; ++slot_index) {
    const SlotModel& slot = slots_[slot_index];
    const RobotModel& m = robots_[slot.robot];
    const int points = static_cast<int>(slot.s.size());
    const Vector3 p_WB = ws->X_WB[slot.robot].translation();
    std::array<double, 2>& base = ws->table_base[slot_index];
    if (base[0] == p_WB.x() && base[1] == p_WB.y()) continue;
    base = {p_WB.x(), p_WB.y()};
    for (int k = 0; k < grid; ++k) {
      EvaluateSlot(slot_index, grid_roll(k), ws, false);
      const int index = slot_index * grid + k;
      Workspace::RollEntry& entry = ws->table[index];
      entry.ok = ws->slot_ok[slot_index];
      entry.violation = ws->slot_violation[slot_index];
      if (!entry.ok) continue;
      JointLimitAccumulator phi;
      double c_sum = 0.0;
      for (int j = 0; j < points; ++j) {
        const int pose = slot.first_pose + j;
        c_sum += ws->pose_c[pose];
        phi.Add(JointLimitCoefficients(ws->pose_q[pose], m.mid, m.half_range));
        ws->table_q[static_cast<size_t>(index) * P + j] = ws->pose_q[pose];
      }
      entry.c = c_sum / points;
      entry.phi = phi.Value();
      entry.p_WJ5 = ws->pose_p_WJ5[slot.first_pose];
      entry.own = -1.0;  // Computed when needed (own_penalty, own_touching).
      entry.own_touching = -1.0;
      entry.own_contact = false;
    }
  }
  // The clearance penalty of a pair's robot with itself and the environment at grid roll k (in
  // Q's units): it depends on that robot's roll only. A guide holds its pose through every
  // insertion pose, where Q counts these pairs again each time.
  auto own_query = [&](int slot_index, int k, bool* contact) {
    int count = 0;
    FillTableSolutions(slot_index, k, ws, &count);
    const int robot = slots_[slot_index].robot;
    return SolutionsPenalty(count, kNoLimit, ClearancePairs{ClearancePairs::Kind::kOwn, robot}, ws,
                            contact) *
           (robots_[robot].guide ? insertion_points_ : 1);
  };
  auto own_penalty = [&](int slot_index, int k) {
    Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
    if (entry.own < 0.0) entry.own = own_query(slot_index, k, nullptr);
    return entry.own;
  };
  // Its lower bound that skips penetration depths (ClearanceQuery::contact); exact, and then
  // also own_penalty's value, when the entry has no contact. Sets *contact when it has one.
  auto own_touching = [&](int slot_index, int k, bool* contact) {
    Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
    if (entry.own_touching < 0.0) {
      entry.own_contact = false;
      // Known exactly: the bound is the value.
      entry.own_touching =
          entry.own >= 0.0 ? entry.own : own_query(slot_index, k, &entry.own_contact);
      if (!entry.own_contact) entry.own = entry.own_touching;
    }
    *contact = *contact || entry.own_contact;
    return entry.own_touching;
  };

  // Per robot (per-robot rolls): its terms of Q at each grid roll, over all its pairs.
  if (per_robot) {
    for (int r = 0; r < n; ++r) {
      const RobotModel& m = robots_[r];
      for (int k = 0; k < grid; ++k) {
        JointLimitAccumulator phi;
        double c_sum = 0.0, violation = 0.0;
        int failures = 0, count = 0;
        for (int i = 0; i < T; ++i) {
          const int slot_index = r * T + i;
          const Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
          if (!entry.ok) {
            ++failures, violation += entry.violation;
            continue;
          }
          const int points = static_cast<int>(slots_[slot_index].s.size());
          c_sum += entry.c * points;
          count += points;
          for (int j = 0; j < points; ++j) {
            phi.Add(JointLimitCoefficients(
                ws->table_q[static_cast<size_t>(slot_index * grid + k) * P + j], m.mid,
                m.half_range));
          }
        }
        ws->robot_failures[r * grid + k] = failures;
        ws->robot_violation[r * grid + k] = violation;
        ws->robot_c[r * grid + k] = count > 0 ? c_sum / count : 0.0;
        ws->robot_phi[r * grid + k] = phi.Value();
        ws->robot_own[r * grid + k] = -1.0;
      }
    }
  }

  // Score of the combination ws->digits for trajectory i (-1: all, per-robot rolls), clearance
  // term excluded; *feasible tells whether it is feasible.
  auto partial_score = [&](int i, bool* feasible) {
    int failures = base_failures;
    double violation = base_violation;
    if (per_robot) {
      for (int r = 0; r < n; ++r) {
        failures += ws->robot_failures[r * grid + ws->digits[r]];
        violation += ws->robot_violation[r * grid + ws->digits[r]];
        ws->combo_c[r] = ws->robot_c[r * grid + ws->digits[r]];
        ws->combo_phi[r] = ws->robot_phi[r * grid + ws->digits[r]];
      }
    } else {
      for (int r = 0; r < n; ++r) {
        const Workspace::RollEntry& entry = ws->table[(r * T + i) * grid + ws->digits[r]];
        if (!entry.ok) ++failures, violation += entry.violation;
        ws->combo_c[r] = entry.c;
        ws->combo_phi[r] = entry.phi;
      }
    }
    *feasible = failures == 0;
    if (failures > 0) {
      const double Q = infeasible_offset_ + kPerFailure * failures + kPerViolation * violation;
      return std::isfinite(Q) ? Q : std::numeric_limits<double>::max();
    }
    double e = 0.0;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (per_robot) {
          double sum = 0.0;
          for (int t = 0; t < T; ++t) {
            const Vector3& p_a = ws->table[(a * T + t) * grid + ws->digits[a]].p_WJ5;
            const Vector3& p_b = ws->table[(b * T + t) * grid + ws->digits[b]].p_WJ5;
            sum += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
          }
          e += sum / T;
        } else {
          const Vector3& p_a = ws->table[(a * T + i) * grid + ws->digits[a]].p_WJ5;
          const Vector3& p_b = ws->table[(b * T + i) * grid + ws->digits[b]].p_WJ5;
          e += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
        }
      }
    }
    return Objective(w, ws->combo_c.data(), ws->combo_phi.data(), n, e);
  };
  // The clearance term of a combination, as Q_i (i >= 0) or Q (-1) weighs it, from the sum of
  // its own penalties and of its pairs between robots.
  const double scale = per_robot ? 1.0 : T;
  auto clearance_term = [&](double penalty) {
    return w.k_clearance * std::min(scale * penalty, kClearanceCap);
  };
  // The pairs between robots for the combination in ws->digits, exact when the score can still
  // beat `best` (`rest`: the score without them).
  // With three robots or more and a roll per trajectory, a combination's pairs between robots are
  // the sum over the robot pairs, each of which depends on two digits only: measured once per
  // trajectory and pair of rolls (ws->between_two), which most combinations share.
  const bool by_robot_pair = !per_robot && n >= 3;
  if (by_robot_pair) ws->between_two.resize(static_cast<std::size_t>(n) * n * grid * grid);
  auto between_robots = [&](int i, double own, double rest, double best) {
    if (n < 2) return 0.0;
    if (!by_robot_pair) {
      const double limit = (best - rest) / (w.k_clearance * scale) - own;
      return TablePenalty(i, limit, ClearancePairs{ClearancePairs::Kind::kBetweenRobots, -1}, ws);
    }
    // (Above the limit the combination cannot win: the rest is not needed.)
    const double limit = (best - rest) / (w.k_clearance * scale) - own;
    double sum = 0.0;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        double& known =
            ws->between_two[((static_cast<std::size_t>(a) * n + b) * grid + ws->digits[a]) * grid +
                            ws->digits[b]];
        if (known < 0.0) {
          known =
              TablePenalty(i, kNoLimit, ClearancePairs{ClearancePairs::Kind::kBetween, a, b}, ws);
        }
        sum += known;
        if (sum > limit) return sum;
      }
    }
    return sum;
  };
  // Sum of the robots' own penalties for the combination in ws->digits.
  auto combination_own = [&](int i) {
    double own = 0.0;
    for (int r = 0; r < n; ++r) {
      const int k = ws->digits[r];
      if (per_robot) {
        double& sum = ws->robot_own[r * grid + k];
        if (sum < 0.0) {
          sum = 0.0;
          for (int t = 0; t < T; ++t) sum += own_penalty(r * T + t, k);
        }
        own += sum;
      } else {
        own += own_penalty(r * T + i, k);
      }
    }
    return own;
  };
  auto decode = [&](long code) {
    for (int r = 0; r < n; ++r) ws->digits[r] = static_cast<int>(code % grid), code /= grid;
  };
  long combinations = 1;
  for (int r = 0; r < n && combinations <= kMaxRollCombinations; ++r) combinations *= grid;

  // Best combination for trajectory i (or all): exhaustive, or coordinate sweeps when too many.
  // Leaves it in ws->digits; returns its score.
  auto best_combination = [&](int i) {
    if (by_robot_pair) std::fill(ws->between_two.begin(), ws->between_two.end(), -1.0);
    double best_Q = std::numeric_limits<double>::infinity();
    long best_code = 0;
    bool feasible = false;
    if (combinations <= kMaxRollCombinations) {
      // Branch and bound: in increasing order of the score without the clearance term, the
      // robots' own penalties first (cached), then the pairs between robots.
      ws->combinations.clear();
      for (long code = 0; code < combinations; ++code) {
        decode(code);
        const double Q = partial_score(i, &feasible);
        if (feasible && clearance) {
          ws->combinations.emplace_back(Q, static_cast<int>(code));
        } else if (Q < best_Q) {
          best_Q = Q, best_code = code;
        }
      }
      // Taken in increasing order from a min-heap, as far as needed: the search stops once the
      // rest of the score reaches the best, mostly long before the last combination, so that
      // sorting them all would order many never looked at. The (score, code) pairs are
      // distinct, so the order is the sorted one.
      std::vector<std::pair<double, int>>& heap = ws->combinations;
      const auto later = std::greater<std::pair<double, int>>();
      std::make_heap(heap.begin(), heap.end(), later);
      auto pop_least = [&] {
        std::pop_heap(heap.begin(), heap.end(), later);
        const std::pair<double, int> least = heap.back();
        heap.pop_back();
        return least;
      };
      // The decoded combination scored exactly (penetration depths included) when it can still
      // win; kept when it does.
      auto score_exactly = [&](double rest, long code) {
        const double own = combination_own(i);
        if (rest + clearance_term(own) >= best_Q) return;
        const double Q = rest + clearance_term(own + between_robots(i, own, rest, best_Q));
        if (Q < best_Q || (Q == best_Q && code < best_code)) best_Q = Q, best_code = code;
      };
      if (per_robot) {
        while (!heap.empty()) {
          const auto [rest, code] = pop_least();
          if (rest >= best_Q) break;
          decode(code);
          score_exactly(rest, code);
        }
        decode(best_code);
        return best_Q;
      }
      // Per-trajectory rolls: penetration depths (the dear query) only for a combination that
      // can still win. Its clearance is first bounded from below with contacts as touching; a
      // combination with a contact waits (deferred, with that bound) until the others have set
      // a best score, which its bound then almost always reaches.
      ws->deferred.clear();
      while (!heap.empty()) {
        const auto [rest, code] = pop_least();
        if (rest >= best_Q) break;
        decode(code);
        bool contact = false;
        double own = 0.0;
        for (int r = 0; r < n; ++r) own += own_touching(r * T + i, ws->digits[r], &contact);
        if (rest + clearance_term(own) >= best_Q) continue;
        if (contact) {
          ws->deferred.emplace_back(rest + clearance_term(own), static_cast<int>(code));
          continue;
        }
        double Q;
        if (best_Q < std::numeric_limits<double>::infinity() || n < 2) {
          Q = rest + clearance_term(own + between_robots(i, own, rest, best_Q));
        } else {
          const double between = TablePenalty(
              i, kNoLimit, ClearancePairs{ClearancePairs::Kind::kBetweenRobots, -1}, ws, &contact);
          Q = rest + clearance_term(own + between);
          if (contact) {
            ws->deferred.emplace_back(Q, static_cast<int>(code));
            continue;
          }
        }
        if (Q < best_Q || (Q == best_Q && code < best_code)) best_Q = Q, best_code = code;
      }
      std::sort(ws->deferred.begin(), ws->deferred.end());
      for (const auto& [bound, code] : ws->deferred) {
        if (bound >= best_Q) break;
        decode(code);
        score_exactly(partial_score(i, &feasible), code);
      }
      decode(best_code);
      return best_Q;
    }
    // Coordinate sweeps from the all-zero-roll combination.
    std::vector<int>& digits = ws->digits;
    std::fill(digits.begin(), digits.end(), grid / 2);
    auto full_score = [&] {
      const double Q = partial_score(i, &feasible);
      if (!feasible || !clearance) return Q;
      const double own = combination_own(i);
      return Q + clearance_term(own + between_robots(i, own, Q, best_Q));
    };
    best_Q = full_score();
    for (int sweep = 0; sweep < 3; ++sweep) {
      bool improved = false;
      for (int r = 0; r < n; ++r) {
        const int kept = digits[r];
        int best_k = kept;
        for (int k = 0; k < grid; ++k) {
          if (k == kept) continue;
          digits[r] = k;
          const double Q = full_score();
          if (Q < best_Q) best_Q = Q, best_k = k, improved = true;
        }
        digits[r] = best_k;
      }
      if (!improved) break;
    }
    return best_Q;
  };

  if (per_robot) {
    const double Q = best_combination(-1);
    for (int r = 0; r < n; ++r) x[2 * n + r] = grid_roll(ws->digits[r]);
    return Q;
  }
  double total = 0.0;
  for (int i = 0; i < T; ++i) {
    total += best_combination(i);
    for (int r = 0; r < n; ++r) x[slots_[r * T + i].roll_index] = grid_roll(ws->digits[r]);
  }
  return total / T;
}

}  // namespace roboplace::planner
