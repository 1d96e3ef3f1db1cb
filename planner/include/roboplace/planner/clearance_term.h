// The interface of the clearance term of Q (k_clearance, clearance_margin): what the cost model
// asks of it and what it sees of one evaluation. The cost model (cost.h) calls it; the collision
// world (collision_world.h) implements it with FCL (MakeClearanceTerm), so neither header needs
// the other.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "roboplace/core/pose.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// The configuration chosen for one robot at one point of one trajectory (feasible poses only).
struct PoseSolution {
  int robot = 0;
  int trajectory = 0;
  double s = 0.0;  ///< 0 = entry, 1 = target.
  JointVector q = JointVector::Zero();
};

/// Which checked pairs a clearance penalty sums (they partition the pairs).
struct ClearancePairs {
  enum class Kind {
    kAll,
    kOwn,            ///< Robot `robot` with itself and with the environment.
    kBetweenRobots,  ///< Bodies of two different robots.
    kBetween,        ///< Bodies of robot `robot` with bodies of robot `other` (robot < other).
  };
  Kind kind = Kind::kAll;
  int robot = -1;
  int other = -1;
};

/// What a clearance term sees of one evaluation.
struct ClearanceQuery {
  const Scene* scene = nullptr;
  const Isometry3* X_WB = nullptr;      ///< [robot], base poses in W.
  const PoseSolution* poses = nullptr;  ///< Every chosen configuration of every robot.
  int num_poses = 0;
  /// The caller only needs the penalty when it is at most this: above it, the term may return any
  /// value above it (and so skip work).
  double limit = std::numeric_limits<double>::infinity();
  ClearancePairs pairs;
  /// When set, the caller asks for a lower bound that skips the dear part, the penetration depth
  /// of pairs in contact: such pairs count as touching (distance 0), and the term sets *contact
  /// when it met one. Without a contact the value is the exact penalty. A term that ignores this
  /// (returns the exact penalty, leaves *contact alone) is correct too.
  bool* contact = nullptr;
};

/// Extension point for the optional clearance term of Q (k_clearance, clearance_margin): the
/// verification code implements it with FCL. Called once per feasible evaluation, from the
/// optimizer's worker threads, each with its own Scratch made by MakeScratch().
class ClearanceTerm {
 public:
  struct Scratch {
    virtual ~Scratch() = default;
  };
  virtual ~ClearanceTerm() = default;
  virtual std::unique_ptr<Scratch> MakeScratch() const { return nullptr; }
  /// Penalty >= 0 (finite), e.g. sum of squared margin violations in m^2; 0 when all clear.
  virtual double Penalty(const ClearanceQuery& query, Scratch* scratch) const = 0;
  /// Pairs counted only below a distance less than the margin (PairLimit), for the plan.
  virtual std::vector<PairLimit> Limits() const { return {}; }
};

}  // namespace roboplace::planner
