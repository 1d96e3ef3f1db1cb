#include "roboplace/planner/criteria.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roboplace/core/conditioning.h"

namespace roboplace::planner {

double PoseConditionNumber(const KinematicState& state, double characteristic_length) {
  return FastConditionNumber(NormalizedJacobian(TcpJacobian(state), characteristic_length));
}

namespace {

constexpr int kN = 6;

// Householder reduction of the symmetric a (lower triangle used, destroyed) to tridiagonal form:
// diagonal d, sub-diagonal e[1..5] (e[0] = 0). Eigenvalues only (Numerical Recipes' tred2
// without the accumulation of transformations).
void Tridiagonalize(double a[kN][kN], double d[kN], double e[kN]) {
  for (int i = kN - 1; i > 0; --i) {
    const int l = i - 1;
    double h = 0.0;
    if (l > 0) {
      double scale = 0.0;
      for (int k = 0; k <= l; ++k) scale += std::abs(a[i][k]);
      if (scale == 0.0) {
        e[i] = a[i][l];
      } else {
        for (int k = 0; k <= l; ++k) {
          a[i][k] /= scale;
          h += a[i][k] * a[i][k];
        }
        double f = a[i][l];
        double g = f >= 0.0 ? -std::sqrt(h) : std::sqrt(h);
        e[i] = scale * g;
        h -= f * g;
        a[i][l] = f - g;
        f = 0.0;
        for (int j = 0; j <= l; ++j) {
          g = 0.0;
          for (int k = 0; k <= j; ++k) g += a[j][k] * a[i][k];
          for (int k = j + 1; k <= l; ++k) g += a[k][j] * a[i][k];
          e[j] = g / h;
          f += e[j] * a[i][j];
        }
        const double hh = f / (h + h);
        for (int j = 0; j <= l; ++j) {
          f = a[i][j];
          e[j] = g = e[j] - hh * f;
          for (int k = 0; k <= j; ++k) a[j][k] -= f * e[k] + g * a[i][k];
        }
      }
    } else {
      e[i] = a[i][l];
    }
    d[i] = h;
  }
  e[0] = 0.0;
  for (int i = 0; i < kN; ++i) d[i] = a[i][i];
}

// Eigenvalues of the symmetric tridiagonal (d, e) by the implicit QL method (tqli), into d.
// Returns false when it did not converge (not seen in practice; the caller falls back).
bool TridiagonalEigenvalues(double d[kN], double e[kN]) {
  for (int i = 1; i < kN; ++i) e[i - 1] = e[i];
  e[kN - 1] = 0.0;
  for (int l = 0; l < kN; ++l) {
    int iterations = 0;
    int m;
    do {
      for (m = l; m < kN - 1; ++m) {
        const double dd = std::abs(d[m]) + std::abs(d[m + 1]);
        if (std::abs(e[m]) <= std::numeric_limits<double>::epsilon() * dd) break;
      }
      if (m != l) {
        if (iterations++ == 60) return false;
        double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
        double r = std::sqrt(g * g + 1.0);
        g = d[m] - d[l] + e[l] / (g + (g >= 0.0 ? r : -r));
        double s = 1.0, c = 1.0, p = 0.0;
        int i;
        for (i = m - 1; i >= l; --i) {
          double f = s * e[i];
          const double b = c * e[i];
          e[i + 1] = r = std::sqrt(f * f + g * g);
          if (r == 0.0) {
            d[i + 1] -= p;
            e[m] = 0.0;
            break;
          }
          s = f / r;
          c = g / r;
          g = d[i + 1] - p;
          r = (d[i] - g) * s + 2.0 * c * b;
          d[i + 1] = g + (p = s * r);
          g = c * r - b;
        }
        if (r == 0.0 && i >= l) continue;
        d[l] -= p;
        e[l] = g;
        e[m] = 0.0;
      }
    } while (m != l);
  }
  return true;
}

}  // namespace

double FastConditionNumber(const Jacobian& J_N) {
  const Jacobian G = J_N.transpose() * J_N;
  double a[kN][kN], d[kN], e[kN];
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j <= i; ++j) a[i][j] = G(i, j);
  }
  Tridiagonalize(a, d, e);
  if (!TridiagonalEigenvalues(d, e)) return ConditionNumber(J_N);
  double lmin = d[0], lmax = d[0];
  for (int i = 1; i < kN; ++i) lmin = std::min(lmin, d[i]), lmax = std::max(lmax, d[i]);
  lmin = std::max(lmin, 0.0);
  // Same rule as ConditionNumber: below this ratio the smallest eigenvalue is rounding noise.
  if (!(lmax > 0.0) || lmin <= lmax * 1e-15) return std::numeric_limits<double>::infinity();
  return std::sqrt(lmax / lmin);
}

JointVector JointLimitCoefficients(const JointVector& q, const JointVector& mid,
                                   const JointVector& half_range) {
  return ((q - mid).array() / half_range.array()).square().matrix();
}

JointVector JointLimitCoefficients(const Robot& robot, const JointVector& q) {
  const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
  return JointLimitCoefficients(q, 0.5 * (lower + upper), 0.5 * (upper - lower));
}

double PoseJointLimitAvoidance(const JointVector& k) {
  JointLimitAccumulator accumulator;
  accumulator.Add(k);
  return accumulator.Value();
}

void JointLimitAccumulator::Add(double k) {
  ++count_;
  const double delta = k - mean_;
  mean_ += delta / count_;
  m2_ += delta * (k - mean_);
}

void JointLimitAccumulator::Add(const JointVector& k) {
  for (int i = 0; i < kNumJoints; ++i) Add(k[i]);
}

double JointLimitAccumulator::mean() const { return mean_; }

double JointLimitAccumulator::std_dev() const {
  return count_ == 0 ? 0.0 : std::sqrt(std::max(0.0, m2_ / count_));
}

double SeparationCriterion(const Vector3& p_a, const Vector3& p_b) {
  const double d = (p_a - p_b).norm();
  return d > 0.0 ? 1.0 / d : std::numeric_limits<double>::infinity();
}

double Objective(const Weights& weights, const double* c, const double* phi, int robots,
                 double e) {
  double sum_c = 0.0, sum_phi = 0.0;
  for (int r = 0; r < robots; ++r) {
    sum_c += c[r];
    sum_phi += phi[r];
  }
  return weights.k1 * sum_c + weights.k2 * sum_phi + weights.k3 * e;
}

}  // namespace roboplace::planner
