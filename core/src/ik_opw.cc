// Closed-form IK of ortho-parallel arms with a spherical wrist (Brandstoetter, Angerer, Hofbaur
// 2014), and the derivation of its parameters from the joint axes of a URDF chain at q = 0.
//
// Canonical geometry at theta = 0, in the canonical base frame C: axis 1 is z through the origin;
// axes 2 and 3 are parallel to y through (a1, *, c1) and (a1, *, c1 + c2); axis 4 is parallel to z
// through (a1 + a2, b, *); axes 5 (y) and 6 (z) meet axis 4 in the wrist centre
// (a1 + a2, b, c1 + c2 + c3); the flange frame E sits c4 further along axis 6 with the
// orientation of C. Rotations: R_CE = Rz(t1) Ry(t2 + t3) Rz(t4) Ry(t5) Rz(t6).
#include <cmath>

#include "ik_internal.h"

namespace roboplace::internal {
namespace {

Matrix3 Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Matrix3 Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

// Closest points of the lines a + s u and b + t v (unit u, v); false when they are parallel.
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

double Sign(double x) { return x < 0.0 ? -1.0 : 1.0; }

}  // namespace

Isometry3 OpwForward(const OpwParameters& p, const Angles& t) {
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  const double cx1 = p.c2 * std::sin(t[1]) + k * std::sin(t[1] + t[2] + psi3) + p.a1;
  const double cz1 = p.c2 * std::cos(t[1]) + k * std::cos(t[1] + t[2] + psi3);
  const Vector3 c = Rz(t[0]) * Vector3(cx1, p.b, 0.0) + Vector3(0.0, 0.0, cz1 + p.c1);
  Isometry3 X = Isometry3::Identity();
  X.linear() = Rz(t[0]) * Ry(t[1] + t[2]) * Rz(t[3]) * Ry(t[4]) * Rz(t[5]);
  X.translation() = c + p.c4 * X.linear().col(2);
  return X;
}

void OpwSolve(const OpwParameters& p, const Isometry3& X_CE, const SolveSettings& settings,
              CanonicalSolutions* out) {
  out->valid.fill(false);
  out->singular.fill(false);
  const Matrix3& R = X_CE.linear();
  const Vector3 c = X_CE.translation() - p.c4 * R.col(2);  // wrist centre

  // Joint 1: the wrist centre is at (rho, b) in the arm's rotated frame.
  const double r2 = c.x() * c.x() + c.y() * c.y();
  double rho2 = r2 - p.b * p.b;
  if (rho2 < 0.0) {
    if (rho2 < -1e-13) return;  // inside the cylinder of radius |b| about axis 1
    rho2 = 0.0;
  }
  const double rho0 = std::sqrt(rho2);
  // Distance of the wrist centre from the singular cylinder of radius |b| about axis 1, computed
  // without the round-off amplification of the square root.
  const double r_plus_b = std::sqrt(r2) + std::abs(p.b);
  const bool shoulder_singular = r_plus_b <= 0.0 || rho2 / r_plus_b < settings.singular;
  double theta1[2], cos1[2], sin1[2];
  if (r2 < settings.degenerate * settings.degenerate && std::abs(p.b) < settings.degenerate) {
    theta1[0] = settings.theta1;  // wrist centre on axis 1: joint 1 is free
    theta1[1] = settings.theta1 + kPi;
    cos1[0] = std::cos(settings.theta1);
    sin1[0] = std::sin(settings.theta1);
    cos1[1] = -cos1[0];
    sin1[1] = -sin1[0];
  } else {
    const double phi = std::atan2(c.y(), c.x());
    const double offset = p.b == 0.0 ? 0.0 : std::atan2(p.b, rho0);
    theta1[0] = phi - offset;
    theta1[1] = phi + offset - kPi;  // atan2(b, -rho0) = pi - atan2(b, rho0)
    // (cx, cy) = Rz(t1) (rho, b) gives cos and sin of t1 without trigonometry.
    const double inv = 1.0 / (rho2 + p.b * p.b);
    cos1[0] = (rho0 * c.x() + p.b * c.y()) * inv;
    sin1[0] = (rho0 * c.y() - p.b * c.x()) * inv;
    cos1[1] = (-rho0 * c.x() + p.b * c.y()) * inv;
    sin1[1] = (-rho0 * c.y() - p.b * c.x()) * inv;
  }

  const double k2 = p.a2 * p.a2 + p.c3 * p.c3;
  const double k = std::sqrt(k2);
  const double psi3 = std::atan2(p.a2, p.c3);
  const double dz = c.z() - p.c1;
  const double inv_2c2k = 1.0 / (2.0 * p.c2 * k);

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double dx = (shoulder == 0 ? rho0 : -rho0) - p.a1;
    double D = (dx * dx + dz * dz - p.c2 * p.c2 - k2) * inv_2c2k;  // cos(t3 + psi3)
    if (D > 1.0) {
      if (D > 1.0 + 1e-10) continue;
      D = 1.0;
    } else if (D < -1.0) {
      if (D < -1.0 - 1e-10) continue;
      D = -1.0;
    }
    const double sin_elbow = std::sqrt(std::max(0.0, 1.0 - D * D));
    const bool elbow_singular = sin_elbow < settings.singular_elbow;
    const double reach_angle = std::atan2(dx, dz);
    // Elbow angle t3 + psi3 and the angle it opens at the shoulder, for the positive sine.
    const double elbow_angle = std::atan2(sin_elbow, D);
    const double shoulder_angle = std::atan2(k * sin_elbow, p.c2 + k * D);
    const double c1 = cos1[shoulder], s1 = sin1[shoulder];
    // N = Rz(t1)^T R, row by row.
    const Vector3 n0 = c1 * R.row(0).transpose() + s1 * R.row(1).transpose();
    const Vector3 n1 = -s1 * R.row(0).transpose() + c1 * R.row(1).transpose();
    const Vector3 n2 = R.row(2).transpose();

    for (int elbow = 0; elbow < 2; ++elbow) {
      // Elbow up: sin(t3 + psi3) > 0 in front, < 0 at the back (see ik.h).
      const double sign = ((shoulder == 0) == (elbow == 0)) ? 1.0 : -1.0;
      const double t3 = sign * elbow_angle - psi3;
      const double t2 = reach_angle - sign * shoulder_angle;
      const double t23 = t2 + t3;
      const double c23 = std::cos(t23), s23 = std::sin(t23);
      // M = Ry(t23)^T N = Rz(t4) Ry(t5) Rz(t6); columns 0 and 2 are enough.
      const double m00 = c23 * n0.x() - s23 * n2.x(), m02 = c23 * n0.z() - s23 * n2.z();
      const double m10 = n1.x(), m12 = n1.z();
      const double m20 = s23 * n0.x() + c23 * n2.x(), m22 = s23 * n0.z() + c23 * n2.z();
      const double s5 = std::sqrt(m02 * m02 + m12 * m12), c5 = m22;
      const double t5 = std::atan2(s5, c5);
      double t4, c4, s4;
      if (s5 > settings.degenerate) {
        t4 = std::atan2(m12, m02);
        c4 = m02 / s5;
        s4 = m12 / s5;
      } else {
        t4 = settings.theta4;  // wrist singularity: only t4 +- t6 is defined
        c4 = std::cos(t4);
        s4 = std::sin(t4);
      }
      // t6 from the rotation left after t4 and t5: exact even when t5 is nearly zero.
      const double t6 = std::atan2(-s4 * m00 + c4 * m10, c5 * (c4 * m00 + s4 * m10) - s5 * m20);
      const bool singular = shoulder_singular || elbow_singular || s5 < settings.singular;
      const int slot = shoulder * 4 + elbow * 2;
      out->theta[slot] = {theta1[shoulder], t2, t3, t4, t5, t6};
      out->theta[slot + 1] = {theta1[shoulder], t2, t3, t4 + kPi, -t5, t6 + kPi};
      out->valid[slot] = out->valid[slot + 1] = true;
      out->singular[slot] = out->singular[slot + 1] = singular;
    }
  }
}

bool DeriveOpw(const ZeroGeometry& zero, IkModel* model, std::string* why) {
  const auto& w = zero.w;
  const auto& pt = zero.p;
  const double tol = kGeometryTolerance;
  if (std::abs(w[0].dot(w[1])) > tol) {
    *why = "axes 1 and 2 are not perpendicular";
    return false;
  }
  if (w[1].cross(w[2]).norm() > tol) {
    *why = "axes 2 and 3 are not parallel";
    return false;
  }
  if (std::abs(w[2].dot(w[3])) > tol) {
    *why = "axis 4 is not perpendicular to axis 3";
    return false;
  }
  if (std::abs(w[3].dot(w[4])) > tol || std::abs(w[4].dot(w[5])) > tol) {
    *why = "wrist axes 4-5 or 5-6 are not perpendicular";
    return false;
  }
  Vector3 w45a, w45b, w56a, w56b;
  if (!ClosestPoints(pt[3], w[3], pt[4], w[4], &w45a, &w45b) ||
      !ClosestPoints(pt[4], w[4], pt[5], w[5], &w56a, &w56b) || (w45a - w45b).norm() > tol ||
      (w56a - w56b).norm() > tol || (w45b - w56a).norm() > tol) {
    *why = "axes 4, 5 and 6 do not meet in one point (no spherical wrist)";
    return false;
  }
  const Vector3 W = (w45a + w45b + w56a + w56b) / 4.0;  // wrist centre in B

  // Canonical frame: origin = foot of B's origin on axis 1; z along axis 1 towards joint 2.
  const Vector3 O = pt[0] - w[0] * w[0].dot(pt[0]);
  Vector3 z = w[0];
  const double c1_guess = (pt[1] - O).dot(z);
  if (c1_guess < -tol || (std::abs(c1_guess) <= tol && z.z() < -tol)) z = -z;
  Vector3 y = (w[1] - z * z.dot(w[1])).normalized();
  Vector3 x = y.cross(z);
  // x points from axis 1 to axis 2 (a1 > 0), else towards the wrist centre at q = 0.
  const double a1_guess = (pt[1] - O).dot(x);
  const double wx_guess = (W - O).dot(x);
  if (a1_guess < -tol || (std::abs(a1_guess) <= tol && wx_guess < -tol)) {
    y = -y;
    x = -x;
  }
  Matrix3 R_BC;
  R_BC.col(0) = x;
  R_BC.col(1) = y;
  R_BC.col(2) = z;
  const auto in_c = [&](const Vector3& p_B) -> Vector3 { return R_BC.transpose() * (p_B - O); };
  const Vector3 P2 = in_c(pt[1]), P3 = in_c(pt[2]), Wc = in_c(W),
                Fc = in_c(zero.X_BF.translation());
  std::array<Vector3, kNumJoints> wc;
  for (int k = 0; k < kNumJoints; ++k) wc[k] = R_BC.transpose() * w[k];

  OpwParameters p;
  std::array<double, 6> offsets{}, signs{};
  p.a1 = P2.x();
  p.c1 = P2.z();
  const double ex = P3.x() - p.a1, ez = P3.z() - p.c1;
  p.c2 = std::hypot(ex, ez);
  if (p.c2 < tol) {
    *why = "axes 2 and 3 coincide";
    return false;
  }
  offsets[1] = std::atan2(ex, ez);
  signs[0] = Sign(wc[0].z());
  signs[1] = Sign(wc[1].y());
  signs[2] = Sign(wc[2].y());

  // Axis 4 direction in the arm plane, pointing from axis 3 towards the wrist centre (c3 > 0).
  const double fx = Wc.x() - P3.x(), fz = Wc.z() - P3.z();
  double d4x = wc[3].x(), d4z = wc[3].z();
  const double d4n = std::hypot(d4x, d4z);
  d4x /= d4n;
  d4z /= d4n;
  if (fx * d4x + fz * d4z < -tol) {
    d4x = -d4x;
    d4z = -d4z;
  }
  const double sigma0 = std::atan2(d4x, d4z);
  offsets[2] = sigma0 - offsets[1];
  p.c3 = fx * d4x + fz * d4z;
  p.a2 = fx * std::cos(sigma0) - fz * std::sin(sigma0);
  p.b = Wc.y();
  signs[3] = Sign(wc[3].x() * d4x + wc[3].z() * d4z);
  if (std::hypot(p.a2, p.c3) < tol) {
    *why = "the wrist centre lies on axis 3";
    return false;
  }

  // Axis 5 = R3 Rz(t4) y; choose its sign so that |offset 4| <= pi/2.
  const Matrix3 R3 = Ry(sigma0);
  const Vector3 u = R3.transpose() * wc[4];
  signs[4] = 1.0;
  offsets[3] = std::atan2(-u.x(), u.y());
  if (std::abs(offsets[3]) > kPi / 2 + 1e-9) {
    signs[4] = -1.0;
    offsets[3] = std::atan2(u.x(), -u.y());
  }
  // Axis 6 = R3 Rz(t4) Ry(t5) z; its sign puts the tip beyond the wrist centre (c4 >= 0).
  const Matrix3 R4 = R3 * Rz(offsets[3]);
  const Vector3 v = R4.transpose() * wc[5];
  const double c4_guess = (Fc - Wc).dot(wc[5]);
  signs[5] = c4_guess < -tol ? -1.0 : (c4_guess > tol ? 1.0 : Sign(v.z()));
  offsets[4] = std::atan2(signs[5] * v.x(), signs[5] * v.z());
  p.c4 = (Fc - Wc).dot(signs[5] * wc[5]);

  Isometry3 X_BC = Isometry3::Identity();
  X_BC.linear() = R_BC;
  X_BC.translation() = O;
  model->kind = IkKind::kOpw;
  model->opw = p;
  FinishModel(
      zero, X_BC, signs, offsets, [&p](const Angles& theta) { return OpwForward(p, theta); },
      model);
  return true;
}

}  // namespace roboplace::internal
