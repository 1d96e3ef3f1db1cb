// Closed-form IK of UR-type arms (three parallel axes 2-4; after Hawkins 2013, "Analytic inverse
// kinematics for the Universal Robots UR-5/UR-10 arms") in standard DH form with
// alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), a = (0, a2, a3, 0, 0, 0), d = (d1, 0, 0, d4, d5, d6),
// and the derivation of those parameters from the joint axes of a URDF chain at q = 0.
//
// Like UR's own tables, a2 and a3 are negative: at theta = 0 the arm reaches along -x of the
// canonical base frame C (DH frame 0), and E is DH frame 6.
#include <cmath>

#include "ik_internal.h"

namespace roboplace::internal {
namespace {

bool ClosestPoints(const Vector3& a, const Vector3& u, const Vector3& b, const Vector3& v,
                   Vector3* on_a, Vector3* on_b) {
  const Vector3 w0 = a - b;
  const double B = u.dot(v), D = u.dot(w0), E = v.dot(w0);
  const double den = 1.0 - B * B;
  if (den < 1e-12) return false;
  *on_a = a + ((B * E - D) / den) * u;
  *on_b = b + ((E - B * D) / den) * v;
  return true;
}

bool Intersect(const Vector3& a, const Vector3& u, const Vector3& b, const Vector3& v,
               Vector3* point) {
  Vector3 on_a, on_b;
  if (!ClosestPoints(a, u, b, v, &on_a, &on_b) || (on_a - on_b).norm() > kGeometryTolerance) {
    return false;
  }
  *point = 0.5 * (on_a + on_b);
  return true;
}

double Sign(double x) { return x < 0.0 ? -1.0 : 1.0; }

}  // namespace

Isometry3 UrForward(const UrParameters& p, const Angles& t) {
  Isometry3 X = Isometry3::Identity();
  for (int k = 0; k < kNumJoints; ++k) {
    const double ct = std::cos(t[k]), st = std::sin(t[k]);
    const double ca = std::cos(p.alpha[k]), sa = std::sin(p.alpha[k]);
    Eigen::Matrix4d T;
    T << ct, -st * ca, st * sa, p.a[k] * ct, st, ct * ca, -ct * sa, p.a[k] * st, 0, sa, ca, p.d[k],
        0, 0, 0, 1;
    X = X * Isometry3(T);
  }
  return X;
}

void UrSolve(const UrParameters& p, const Isometry3& X_CE, const SolveSettings& settings,
             CanonicalSolutions* out) {
  out->valid.fill(false);
  out->singular.fill(false);
  const double d1 = p.d[0], a2 = p.a[1], a3 = p.a[2], d4 = p.d[3], d5 = p.d[4], d6 = p.d[5];
  const Matrix3& R = X_CE.linear();
  const Vector3 x6 = R.col(0), y6 = R.col(1), z6 = R.col(2);
  const Vector3 P5 = X_CE.translation() - d6 * z6;  // where axes 5 and 6 meet

  // Joint 1: P5 lies at lateral offset d4 from the arm plane, P5 . z1 = r sin(t1 - alpha) = d4.
  const double r2 = P5.x() * P5.x() + P5.y() * P5.y();
  double lateral2 = r2 - d4 * d4;
  if (lateral2 < 0.0) {
    if (lateral2 < -1e-13) return;
    lateral2 = 0.0;
  }
  // Distance of P5 from the singular cylinder of radius |d4| about axis 1.
  const double r_plus_d4 = std::sqrt(r2) + std::abs(d4);
  const bool shoulder_singular = r_plus_d4 <= 0.0 || lateral2 / r_plus_d4 < settings.singular;
  double theta1[2];
  if (r2 < settings.degenerate * settings.degenerate && std::abs(d4) < settings.degenerate) {
    theta1[0] = settings.theta1;
    theta1[1] = settings.theta1 + kPi;
  } else {
    const double alpha = std::atan2(P5.y(), P5.x());
    const double beta = std::atan2(d4, std::sqrt(lateral2));
    theta1[0] = alpha + kPi - beta;  // front: P5 on the -x1 side, where the arm reaches
    theta1[1] = alpha + beta;
  }
  const double inv_2a2a3 = 1.0 / (2.0 * a2 * a3);
  const double reach_min = std::abs(std::abs(a2) - std::abs(a3)), reach_max = -a2 - a3;

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double t1 = theta1[shoulder];
    const double c1 = std::cos(t1), s1 = std::sin(t1);
    const Vector3 x1(c1, s1, 0.0), z1(s1, -c1, 0.0);  // arm plane direction and lateral axis
    // Axis 6 makes angle t5 with the lateral axis z1 (= y4).
    const double c5 = z6.dot(z1);
    const double z6x = z6.dot(x1);
    const double s5_abs = std::sqrt(z6x * z6x + z6.z() * z6.z());
    const double t5_abs = std::atan2(s5_abs, c5);
    const double x6z = x6.dot(z1), y6z = y6.dot(z1);
    // The origin of DH frame 3 is Q - d5 z4, relative to the shoulder (0, 0, d1).
    const Vector3 Q = P5 - d4 * z1;
    const double qx = Q.dot(x1), qz = Q.z() - d1;
    for (int flip = 0; flip < 2; ++flip) {
      const double sign5 = flip == 0 ? 1.0 : -1.0;
      double t6;
      Vector3 z4;
      if (s5_abs > settings.degenerate) {
        t6 = std::atan2(-sign5 * y6z, sign5 * x6z);
        z4 = -(std::sin(t6) * x6 + std::cos(t6) * y6);  // z4 = -y5
      } else {
        // Wrist singularity: axes 4 and 6 are parallel and joint 6 is free. Take the preferred
        // t6 (flip: + pi, as off the singularity) if the elbow then reaches, else the middle of
        // the nearest range of t234 = angle of z4 in which it does.
        t6 = settings.theta6 + (flip == 0 ? 0.0 : kPi);
        z4 = -(std::sin(t6) * x6 + std::cos(t6) * y6);
        const double q_norm = std::hypot(qx, qz);
        const double reach2 = (qx - d5 * z4.dot(x1)) * (qx - d5 * z4.dot(x1)) +
                              (qz - d5 * z4.z()) * (qz - d5 * z4.z());
        if (reach2 < reach_min * reach_min || reach2 > reach_max * reach_max) {
          // |Q - d5 z4|^2 = |Q|^2 + d5^2 - 2 d5 |Q| cos(t234 - angle of Q).
          const double den = 2.0 * d5 * q_norm;
          if (!(den > 0.0)) continue;
          const double c_hi = (q_norm * q_norm + d5 * d5 - reach_min * reach_min) / den;
          const double c_lo = (q_norm * q_norm + d5 * d5 - reach_max * reach_max) / den;
          if (c_lo > 1.0 || c_hi < -1.0 || c_lo > c_hi) continue;
          const double delta_lo = std::acos(std::min(1.0, c_hi));
          const double delta_hi = std::acos(std::max(-1.0, c_lo));
          const double q_angle = std::atan2(qx, -qz);
          const double preferred = Wrap(std::atan2(z4.dot(x1), -z4.z()) - q_angle);
          const double t234 = q_angle + (preferred < 0.0 ? -0.5 : 0.5) * (delta_lo + delta_hi);
          z4 = std::sin(t234) * x1 - std::cos(t234) * Vector3::UnitZ();
          t6 = std::atan2(-z4.dot(x6), -z4.dot(y6));
        }
      }
      const double t234 = std::atan2(z4.dot(x1), -z4.z());
      // Planar 2R for the origin of DH frame 3.
      const double u = qx - d5 * z4.dot(x1), v = qz - d5 * z4.z();
      double D = (u * u + v * v - a2 * a2 - a3 * a3) * inv_2a2a3;  // cos(t3)
      if (D > 1.0) {
        if (D > 1.0 + 1e-10) continue;
        D = 1.0;
      } else if (D < -1.0) {
        if (D < -1.0 - 1e-10) continue;
        D = -1.0;
      }
      const double s3_abs = std::sqrt(std::max(0.0, 1.0 - D * D));
      const bool singular =
          shoulder_singular || s5_abs < settings.singular || s3_abs < settings.singular_elbow;
      const double plane_angle = std::atan2(v, u);
      for (int elbow = 0; elbow < 2; ++elbow) {
        // Elbow up: sin(t3) > 0 in front, < 0 at the back (see ik.h).
        const double s3 = ((shoulder == 0) == (elbow == 0)) ? s3_abs : -s3_abs;
        const double t3 = std::atan2(s3, D);
        const double t2 = plane_angle - std::atan2(a3 * s3, a2 + a3 * D);
        const int slot = shoulder * 4 + elbow * 2 + flip;
        out->theta[slot] = {t1, t2, t3, t234 - t2 - t3, sign5 * t5_abs, t6};
        out->valid[slot] = true;
        out->singular[slot] = singular;
      }
    }
  }
}

bool DeriveUr(const ZeroGeometry& zero, IkModel* model, std::string* why) {
  const auto& w = zero.w;
  const auto& pt = zero.p;
  const double tol = kGeometryTolerance;
  Vector3 S, P4, P5;
  if (std::abs(w[0].dot(w[1])) > tol) {
    *why = "axes 1 and 2 are not perpendicular";
    return false;
  }
  if (!Intersect(pt[0], w[0], pt[1], w[1], &S)) {
    *why = "axes 1 and 2 do not intersect";
    return false;
  }
  if (w[1].cross(w[2]).norm() > tol || w[2].cross(w[3]).norm() > tol) {
    *why = "axes 2, 3 and 4 are not parallel";
    return false;
  }
  if (std::abs(w[3].dot(w[4])) > tol || !Intersect(pt[3], w[3], pt[4], w[4], &P4)) {
    *why = "axes 4 and 5 are not perpendicular and intersecting";
    return false;
  }
  if (std::abs(w[4].dot(w[5])) > tol || !Intersect(pt[4], w[4], pt[5], w[5], &P5)) {
    *why = "axes 5 and 6 are not perpendicular and intersecting";
    return false;
  }

  std::array<double, 6> offsets{}, signs{1, 1, 1, 1, 1, 1};
  const Vector3 O = pt[0] - w[0] * w[0].dot(pt[0]);
  Vector3 z0 = w[0];
  const double d1_guess = (S - O).dot(z0);
  if (d1_guess < -tol || (std::abs(d1_guess) <= tol && z0.z() < -tol)) z0 = -z0;
  signs[0] = Sign(w[0].dot(z0));
  const double d1 = (S - O).dot(z0);

  // Axis 2 = z1 = -y0 at t1 = 0; its sign keeps |offset 2| <= pi/2 (the URDF zero reaches forward).
  Vector3 x0, y0, z1;
  double a2 = 0, o2 = 0;
  for (double s2 : {1.0, -1.0}) {
    z1 = s2 * (w[1] - z0 * z0.dot(w[1])).normalized();
    y0 = -z1;
    x0 = y0.cross(z0);
    const Vector3 e = pt[2] - S;
    a2 = -std::hypot(e.dot(x0), e.dot(z0));
    o2 = std::atan2(-e.dot(z0), -e.dot(x0));
    signs[1] = s2;
    if (std::abs(o2) <= kPi / 2 + 1e-9) break;
  }
  offsets[1] = o2;
  signs[2] = Sign(w[2].dot(z1));
  const Vector3 f = pt[3] - pt[2];
  const double a3 = -std::hypot(f.dot(x0), f.dot(z0));
  const double o23 = std::atan2(-f.dot(z0), -f.dot(x0));
  offsets[2] = WrapToPi(o23 - o2);
  signs[3] = Sign(w[3].dot(z1));
  if (-a2 < tol || -a3 < tol) {
    *why = "axes 2, 3 and 4 do not span a planar two-link arm";
    return false;
  }
  const double d4 = (P4 - S).dot(z1);

  // Axis 5 = z4 = sin(t234) x1 - cos(t234) z0; its sign keeps |offset 4| <= pi/2.
  Vector3 z4;
  double t234 = 0;
  for (double s5 : {1.0, -1.0}) {
    z4 = s5 * w[4];
    t234 = std::atan2(z4.dot(x0), -z4.dot(z0));
    signs[4] = s5;
    offsets[3] = WrapToPi(t234 - o23);
    if (std::abs(offsets[3]) <= kPi / 2 + 1e-9) break;
  }
  const double d5 = (P5 - P4).dot(z4);
  // Axis 6 = z5 = -sin(t5) x4 + cos(t5) y4; its sign puts the tip beyond P5 (d6 >= 0).
  const Vector3 x4 = std::cos(t234) * x0 + std::sin(t234) * z0;
  const Vector3& y4 = z1;
  const Vector3 F = zero.X_BF.translation();
  const double d6_guess = (F - P5).dot(w[5]);
  signs[5] = d6_guess < -tol ? -1.0 : (d6_guess > tol ? 1.0 : Sign(w[5].dot(y4)));
  const Vector3 z5 = signs[5] * w[5];
  offsets[4] = std::atan2(-z5.dot(x4), z5.dot(y4));
  const double d6 = (F - P5).dot(z5);

  UrParameters p;
  p.d = {d1, 0.0, 0.0, d4, d5, d6};
  p.a = {0.0, a2, a3, 0.0, 0.0, 0.0};
  p.alpha = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};

  Isometry3 X_BC = Isometry3::Identity();
  X_BC.linear().col(0) = x0;
  X_BC.linear().col(1) = y0;
  X_BC.linear().col(2) = z0;
  X_BC.translation() = O;
  model->kind = IkKind::kUr;
  model->ur = p;
  FinishModel(
      zero, X_BC, signs, offsets, [&p](const Angles& theta) { return UrForward(p, theta); }, model);
  return true;
}

}  // namespace roboplace::internal
