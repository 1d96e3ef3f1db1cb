// The distance of two convex shapes by GJK (internal): Gilbert, Johnson and Keerthi's search
// over the Minkowski difference, on support functions that are exact for boxes, cylinders and
// vertex sets (a convex hull's vertices, searched by hill climbing over its edges), with spheres
// and capsules as a point or segment and a margin. Every answer comes with its own certificate:
// the distance between its witness points bounds the distance from above, and the gap along the
// line through them bounds it from below.
#pragma once

#include <fcl/fcl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>
#include <vector>

#include "roboplace/core/pose.h"

namespace roboplace::planner::collision {

// The vertex neighbours of a convex hull (compressed rows: those of vertex i are
// neighbours[offsets[i] .. offsets[i + 1])), for the support search by hill climbing, and the
// hull's extreme vertices along its frame's axes and diagonals, where a climb starts from the best
// of them.
struct HullAdjacency {
  std::vector<int> offsets;
  std::vector<int> neighbours;
  std::vector<int> starts;
};

// The vertex of `vertices` furthest along d: with their `adjacency`, by hill climbing from `at`
// (or, when negative, from the best of `starts`, else of adjacency's starts), else by a pass over
// all of them. A vertex no neighbour of which lies further along d is the furthest of a convex
// polytope.
inline int FurthestVertex(const std::vector<fcl::Vector3d>& vertices,
                          const HullAdjacency* adjacency, const std::vector<int>* starts,
                          const Vector3& d, int at = -1) {
  if (adjacency == nullptr) {
    int best = 0;
    double most = d.dot(vertices[0]);
    for (int i = 1; i < static_cast<int>(vertices.size()); ++i) {
      const double value = d.dot(vertices[i]);
      if (value > most) {
        most = value;
        best = i;
      }
    }
    return best;
  }
  if (at < 0) {
    const std::vector<int>& from = starts != nullptr ? *starts : adjacency->starts;
    at = from.empty() ? 0 : from[0];
    double best = d.dot(vertices[at]);
    for (const int i : from) {
      const double value = d.dot(vertices[i]);
      if (value > best) {
        best = value;
        at = i;
      }
    }
  }
  double most = d.dot(vertices[at]);
  for (bool moved = true; moved;) {
    moved = false;
    const int end = adjacency->offsets[at + 1];
    for (int k = adjacency->offsets[at]; k < end; ++k) {
      const int next = adjacency->neighbours[k];
      const double value = d.dot(vertices[next]);
      if (value > most) {
        most = value;
        at = next;
        moved = true;
      }
    }
  }
  return at;
}

// A convex shape as GJK sees it, placed in W: a core and a margin (every point within `margin`
// of the core belongs to the shape).
struct ConvexCore {
  enum class Kind { kPoint, kSegment, kBox, kCylinder, kVertices, kTriangle };
  Kind kind = Kind::kPoint;
  Matrix3 R_WS = Matrix3::Identity();
  Vector3 p_WS = Vector3::Zero();
  // kBox: half edges; kCylinder: (radius, 0, half length); kSegment: (0, 0, half length). The
  // axis of a cylinder or segment is S's z.
  Vector3 half = Vector3::Zero();
  // kVertices: the vertices in S, their edges (hill climbing, else a pass over all of them), and
  // the vertices to start the first climb from (else the adjacency's own).
  const std::vector<fcl::Vector3d>* vertices = nullptr;
  const HullAdjacency* adjacency = nullptr;
  const std::vector<int>* starts = nullptr;
  // kTriangle: its corners in W (R_WS and p_WS are not used).
  std::array<Vector3, 3> corners{Vector3::Zero(), Vector3::Zero(), Vector3::Zero()};
  double margin = 0.0;
  // The vertex the last support search ended at: the next starts there (GJK's successive
  // directions are close). Local to one distance query, so answers do not depend on history.
  mutable int at = -1;

  // Whether it can be measured (a vertex set without vertices cannot).
  bool Measurable() const { return kind != Kind::kVertices || vertices != nullptr; }

  // A point of the core furthest along d (in W).
  Vector3 Support(const Vector3& d) const {
    if (kind == Kind::kTriangle) {
      const double d0 = d.dot(corners[0]), d1 = d.dot(corners[1]), d2 = d.dot(corners[2]);
      return d0 >= d1 ? (d0 >= d2 ? corners[0] : corners[2]) : (d1 >= d2 ? corners[1] : corners[2]);
    }
    const Vector3 d_S = R_WS.transpose() * d;
    Vector3 x_S = Vector3::Zero();
    switch (kind) {
      case Kind::kPoint:
        break;
      case Kind::kSegment:
        x_S.z() = d_S.z() >= 0.0 ? half.z() : -half.z();
        break;
      case Kind::kBox:
        x_S = Vector3(d_S.x() >= 0.0 ? half.x() : -half.x(), d_S.y() >= 0.0 ? half.y() : -half.y(),
                      d_S.z() >= 0.0 ? half.z() : -half.z());
        break;
      case Kind::kCylinder: {
        const double radial = std::hypot(d_S.x(), d_S.y());
        if (radial > 0.0) {
          x_S.x() = half.x() * d_S.x() / radial;
          x_S.y() = half.x() * d_S.y() / radial;
        }
        x_S.z() = d_S.z() >= 0.0 ? half.z() : -half.z();
        break;
      }
      case Kind::kVertices:
        at = FurthestVertex(*vertices, adjacency, starts, d_S, at);
        x_S = (*vertices)[at];
        break;
      case Kind::kTriangle:
        break;
    }
    return R_WS * x_S + p_WS;
  }
};

// What GjkDistance found: the distance lies in [lower, upper], `upper` being the distance of the
// witness points p_WA (of a) and p_WB (of b). Not `separated`: the shapes may touch or overlap
// (no bounds then).
struct ConvexDistance {
  bool separated = false;
  double upper = 0.0;
  double lower = 0.0;
  Vector3 p_WA = Vector3::Zero();
  Vector3 p_WB = Vector3::Zero();
};

namespace gjk {

// One vertex of the simplex: w = a - b of the two supports.
struct Vertex {
  Vector3 w, a, b;
};

// The point of the simplex `s` (n vertices) closest to the origin, as weights of its vertices;
// the simplex is reduced to the vertices of positive weight. False: the origin lies inside the
// tetrahedron.
inline bool ClosestToOrigin(std::array<Vertex, 4>* s, int* n, std::array<double, 4>* weights);

inline void Keep(std::array<Vertex, 4>* s, int* n, std::array<double, 4>* weights,
                 std::initializer_list<std::pair<int, double>> kept) {
  std::array<Vertex, 4> old = *s;
  int k = 0;
  for (const auto& [index, weight] : kept) {
    (*s)[k] = old[index];
    (*weights)[k] = weight;
    ++k;
  }
  *n = k;
}

// The closest point of triangle (0, 1, 2) of `s` to the origin (Ericson, Real-Time Collision
// Detection 5.1.5), as the kept vertices and their weights.
inline void ClosestOnTriangle(const std::array<Vertex, 4>& s, int i0, int i1, int i2,
                              std::array<std::pair<int, double>, 3>* kept, int* count) {
  const Vector3& a = s[i0].w;
  const Vector3& b = s[i1].w;
  const Vector3& c = s[i2].w;
  const Vector3 ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    *kept = {{{i0, 1.0}}};
    *count = 1;
    return;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    *kept = {{{i1, 1.0}}};
    *count = 1;
    return;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    *kept = {{{i0, 1.0 - t}, {i1, t}}};
    *count = 2;
    return;
  }
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    *kept = {{{i2, 1.0}}};
    *count = 1;
    return;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    *kept = {{{i0, 1.0 - t}, {i2, t}}};
    *count = 2;
    return;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    *kept = {{{i1, 1.0 - t}, {i2, t}}};
    *count = 2;
    return;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {  // Degenerate (a sliver): its best edge.
    double best = 0.0;
    *count = 0;
    for (const auto& [p, q] : {std::pair{i0, i1}, std::pair{i0, i2}, std::pair{i1, i2}}) {
      const Vector3 e = s[q].w - s[p].w;
      const double ee = e.squaredNorm();
      const double t = ee > 0.0 ? std::clamp(-s[p].w.dot(e) / ee, 0.0, 1.0) : 0.0;
      const double dd = (s[p].w + t * e).squaredNorm();
      if (*count == 0 || dd < best) {
        best = dd;
        *kept = {{{p, 1.0 - t}, {q, t}}};
        *count = 2;
      }
    }
    return;
  }
  *kept = {{{i0, va / sum}, {i1, vb / sum}, {i2, vc / sum}}};
  *count = 3;
}

inline Vector3 Combine(const std::array<Vertex, 4>& s,
                       const std::array<std::pair<int, double>, 3>& kept, int count) {
  Vector3 x = Vector3::Zero();
  for (int k = 0; k < count; ++k) x += kept[k].second * s[kept[k].first].w;
  return x;
}

inline bool ClosestToOrigin(std::array<Vertex, 4>* s, int* n, std::array<double, 4>* weights) {
  std::array<Vertex, 4>& v = *s;
  switch (*n) {
    case 1:
      (*weights)[0] = 1.0;
      return true;
    case 2: {
      const Vector3 e = v[1].w - v[0].w;
      const double ee = e.squaredNorm();
      const double t = ee > 0.0 ? -v[0].w.dot(e) / ee : 0.0;
      if (t <= 0.0) {
        Keep(s, n, weights, {{0, 1.0}});
      } else if (t >= 1.0) {
        Keep(s, n, weights, {{1, 1.0}});
      } else {
        Keep(s, n, weights, {{0, 1.0 - t}, {1, t}});
      }
      return true;
    }
    case 3: {
      std::array<std::pair<int, double>, 3> kept;
      int count = 0;
      ClosestOnTriangle(v, 0, 1, 2, &kept, &count);
      std::array<Vertex, 4> old = v;
      for (int k = 0; k < count; ++k) {
        v[k] = old[kept[k].first];
        (*weights)[k] = kept[k].second;
      }
      *n = count;
      return true;
    }
    default: {
      // The faces the origin lies beyond (opposite the fourth vertex; all of them when the
      // tetrahedron is flat), each measured; none: the origin is inside.
      constexpr std::array<std::array<int, 4>, 4> kFaces = {
          {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}}};
      double best = -1.0;
      std::array<std::pair<int, double>, 3> best_kept;
      int best_count = 0;
      for (const auto& f : kFaces) {
        const Vector3& a = v[f[0]].w;
        const Vector3 normal = (v[f[1]].w - a).cross(v[f[2]].w - a);
        const double origin_side = -normal.dot(a);
        const double other_side = normal.dot(v[f[3]].w - a);
        const bool flat = std::abs(other_side) <= 1e-12 * (1.0 + normal.norm());
        if (!flat && origin_side * other_side >= 0.0) continue;  // The origin is on its inside.
        std::array<std::pair<int, double>, 3> kept;
        int count = 0;
        ClosestOnTriangle(v, f[0], f[1], f[2], &kept, &count);
        const double dd = Combine(v, kept, count).squaredNorm();
        if (best < 0.0 || dd < best) {
          best = dd;
          best_kept = kept;
          best_count = count;
        }
      }
      if (best < 0.0) return false;
      std::array<Vertex, 4> old = v;
      for (int k = 0; k < best_count; ++k) {
        v[k] = old[best_kept[k].first];
        (*weights)[k] = best_kept[k].second;
      }
      *n = best_count;
      return true;
    }
  }
}

}  // namespace gjk

// The distance of the convex shapes a and b, searched from the direction `from_a_to_b` (the line
// between their centres, say) until its bounds lie within `tolerance` of each other, its lower
// bound reaches `enough` or `max_iterations` supports were taken (the bounds hold either way,
// further apart).
inline ConvexDistance GjkDistance(const ConvexCore& a, const ConvexCore& b,
                                  const Vector3& from_a_to_b, double tolerance = 1e-9,
                                  int max_iterations = 64,
                                  double enough = std::numeric_limits<double>::infinity()) {
  using gjk::Vertex;
  ConvexDistance result;
  a.at = -1;
  b.at = -1;
  std::array<Vertex, 4> s;
  std::array<double, 4> weights{1.0, 0.0, 0.0, 0.0};
  Vector3 d = from_a_to_b.squaredNorm() > 0.0 ? from_a_to_b : Vector3::UnitX();
  s[0].a = a.Support(d);
  s[0].b = b.Support(-d);
  s[0].w = s[0].a - s[0].b;
  int n = 1;
  Vector3 v = s[0].w;  // The point of a - b nearest the origin found so far.
  double lower = -std::numeric_limits<double>::infinity();
  const double margins = a.margin + b.margin;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const double vv = v.squaredNorm();
    if (!(vv > 1e-24)) return result;  // The cores touch.
    const double norm = std::sqrt(vv);
    Vertex w;
    w.a = a.Support(-v);
    w.b = b.Support(v);
    w.w = w.a - w.b;
    // Every point x of a - b has v . x >= v . w: the gap along v.
    lower = std::max(lower, v.dot(w.w) / norm);
    if (lower > margins && (norm - lower <= tolerance || lower - margins >= enough)) break;
    if (lower <= margins && norm <= margins) return result;  // Within the margins: touching.
    bool seen = false;
    for (int k = 0; k < n; ++k) seen = seen || s[k].w == w.w;
    if (seen) break;
    s[n++] = w;
    if (!gjk::ClosestToOrigin(&s, &n, &weights)) return result;  // The origin is inside.
    Vector3 next = Vector3::Zero();
    for (int k = 0; k < n; ++k) next += weights[k] * s[k].w;
    if (next.squaredNorm() >= vv) break;  // No progress (rounding): v stays.
    v = next;
  }
  Vector3 p_A = Vector3::Zero(), p_B = Vector3::Zero();
  double total = 0.0;
  for (int k = 0; k < n; ++k) total += weights[k];
  if (!(total > 0.0)) return result;
  for (int k = 0; k < n; ++k) {
    p_A += (weights[k] / total) * s[k].a;
    p_B += (weights[k] / total) * s[k].b;
  }
  const double core = (p_A - p_B).norm();
  if (!(core > margins) || !(lower > margins) || !std::isfinite(core)) return result;
  const Vector3 u = (p_B - p_A) / core;  // From a towards b.
  result.separated = true;
  result.p_WA = p_A + a.margin * u;
  result.p_WB = p_B - b.margin * u;
  result.upper = core - margins;
  result.lower = std::min(lower, core) - margins;
  return result;
}

}  // namespace roboplace::planner::collision
