#include "reference/hand_nelder_mead.h"

#include <algorithm>
#include <cmath>

namespace roboplace::planner::reference {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kReflection = 1.0, kExpansion = 2.0, kContraction = 0.5, kShrink = 0.5;

// a and b equal up to rounding (relative 1e-13).
bool Close(double a, double b) { return std::abs(a - b) <= 1e-13 * (std::abs(a) + std::abs(b)); }

bool Infinite(double v) { return std::abs(v) >= HUGE_VAL * 0.99 || std::isinf(v); }

// One search: m free variables, the simplex as m + 1 rows of m values.
class Search {
 public:
  Search(const BoundedObjective& f, const NelderMeadSettings& settings, std::vector<double>* x)
      : f_(f), settings_(settings), x_(x), full_(*x) {
    for (size_t i = 0; i < x->size(); ++i) {
      if (settings.lower[i] != settings.upper[i]) free_.push_back(static_cast<int>(i));
    }
    m_ = static_cast<int>(free_.size());
    for (const int i : free_)
      lower_.push_back(settings.lower[i]), upper_.push_back(settings.upper[i]);
    rows_.assign(static_cast<size_t>(m_ + 1) * m_, 0.0);
    values_.assign(m_ + 1, kInfinity);
    centroid_.assign(m_, 0.0);
    trial_.assign(m_, 0.0);
  }

  int Run() {
    std::vector<double> start(m_);
    for (int a = 0; a < m_; ++a) start[a] = (*x_)[free_[a]];
    double value = 0.0;
    if (!Evaluate(start.data(), kInfinity, &value) || m_ == 0) return calls_;
    std::copy(start.begin(), start.end(), Row(0));
    values_[0] = value;
    if (!FirstSimplex()) return calls_;
    Iterate();
    return calls_;
  }

 private:
  double* Row(int i) { return rows_.data() + static_cast<size_t>(i) * m_; }

  // (value, index) order of the vertices.
  bool Before(int i, int j) const {
    return values_[i] < values_[j] || (values_[i] == values_[j] && i < j);
  }

  // f at the free variables v; false when the search must end (asked to, or out of budget).
  bool Evaluate(const double* v, double bound, double* value) {
    for (int a = 0; a < m_; ++a) full_[free_[a]] = v[a];
    bool stop = false;
    *value = f_(full_.data(), bound, &stop);
    ++calls_;
    if (stop) return false;
    if (*value <= best_) {
      best_ = *value, *x_ = full_;
      best_free_.assign(v, v + m_);
    }
    return calls_ < settings_.max_evaluations;
  }

  // out = from + scale * (from - away), pinned to the bounds; false when out coincides with
  // `from` or with `away` (the simplex has collapsed there). out may alias away.
  bool Step(double* out, const double* from, double scale, const double* away) const {
    bool at_from = true, at_away = true;
    for (int a = 0; a < m_; ++a) {
      const double v = std::clamp(from[a] + scale * (from[a] - away[a]), lower_[a], upper_[a]);
      at_from = at_from && Close(v, from[a]);
      at_away = at_away && Close(v, away[a]);
      out[a] = v;
    }
    return !(at_from || at_away);
  }

  // Vertex a + 1: the best point so far (as in NLopt: the start, or a vertex before a that was
  // no worse) moved by steps[a] along a, turned back or shortened at a bound.
  bool FirstSimplex() {
    for (int a = 0; a < m_; ++a) {
      double* row = Row(a + 1);
      std::copy(best_free_.begin(), best_free_.end(), row);
      const double x = best_free_[a], step = std::abs(settings_.steps[free_[a]]);
      double& v = row[a];
      v += settings_.steps[free_[a]];
      if (v > upper_[a]) v = upper_[a] - x > 0.1 * step ? upper_[a] : x - step;
      if (v < lower_[a]) {
        if (x - lower_[a] > 0.1 * step) {
          v = lower_[a];
        } else {
          v = x + step;
          if (v > upper_[a])
            v = 0.5 * ((upper_[a] - x > x - lower_[a] ? upper_[a] : lower_[a]) + x);
        }
      }
      if (Close(v, x)) return false;  // no room for a first simplex along a
      if (!Evaluate(row, kInfinity, &values_[a + 1])) return false;
    }
    return true;
  }

  void Iterate() {
    const double inverse_m = 1.0 / m_;
    while (true) {
      int low = 0, high = 0;
      for (int i = 1; i <= m_; ++i) {
        if (Before(i, low)) low = i;
        if (Before(high, i)) high = i;
      }
      int second = high == 0 ? 1 : 0;
      for (int i = 0; i <= m_; ++i) {
        if (i != high && Before(second, i)) second = i;
      }
      const double f_low = values_[low], f_high = values_[high];
      const double ftol = settings_.ftol_rel;
      if (!Infinite(f_high) &&
          (std::abs(f_low - f_high) < ftol * (std::abs(f_low) + std::abs(f_high)) * 0.5 ||
           (ftol > 0.0 && f_low == f_high))) {
        return;
      }
      // Centroid of all but the worst, and the simplex's extent about it.
      std::fill(centroid_.begin(), centroid_.end(), 0.0);
      for (int i = 0; i <= m_; ++i) {
        if (i == high) continue;
        const double* row = Row(i);
        for (int a = 0; a < m_; ++a) centroid_[a] += row[a];
      }
      for (int a = 0; a < m_; ++a) centroid_[a] *= inverse_m;
      bool collapsed = true;
      for (int a = 0; a < m_; ++a) {
        double extent = 0.0;
        for (int i = 0; i <= m_; ++i) extent = std::max(extent, std::abs(Row(i)[a] - centroid_[a]));
        const double edge = extent + centroid_[a];
        collapsed =
            collapsed && !Infinite(edge) && std::abs(centroid_[a] - edge) < settings_.xtol_abs;
      }
      if (collapsed) return;

      double* worst = Row(high);
      double f_reflected = 0.0;
      if (!Step(trial_.data(), centroid_.data(), kReflection, worst)) return;
      if (!Evaluate(trial_.data(), f_high, &f_reflected)) return;
      if (f_reflected < f_low) {
        double f_expanded = 0.0;
        if (!Step(worst, centroid_.data(), kExpansion, worst)) return;
        if (!Evaluate(worst, f_reflected, &f_expanded)) return;
        if (f_expanded >= f_reflected) {
          f_expanded = f_reflected;
          std::copy(trial_.begin(), trial_.end(), worst);
        }
        values_[high] = f_expanded;
      } else if (f_reflected < values_[second]) {
        std::copy(trial_.begin(), trial_.end(), worst);
        values_[high] = f_reflected;
      } else {
        const double scale = f_high <= f_reflected ? -kContraction : kContraction;
        double f_contracted = 0.0;
        if (!Step(trial_.data(), centroid_.data(), scale, worst)) return;
        if (!Evaluate(trial_.data(), std::min(f_reflected, f_high), &f_contracted)) return;
        if (f_contracted < f_reflected && f_contracted < f_high) {
          std::copy(trial_.begin(), trial_.end(), worst);
          values_[high] = f_contracted;
        } else {
          // Shrink towards the best vertex.
          const double* best = Row(low);
          for (int i = 0; i <= m_; ++i) {
            if (i == low) continue;
            if (!Step(Row(i), best, -kShrink, Row(i))) return;
            if (!Evaluate(Row(i), kInfinity, &values_[i])) return;
          }
        }
      }
    }
  }

  const BoundedObjective& f_;
  const NelderMeadSettings& settings_;
  std::vector<double>* x_;
  std::vector<double> full_;  ///< Every variable, the held ones at their bound.
  std::vector<int> free_;
  std::vector<double> best_free_;  ///< The free variables of *x_.
  int m_ = 0;
  std::vector<double> lower_, upper_;
  std::vector<double> rows_, values_, centroid_, trial_;
  int calls_ = 0;
  double best_ = kInfinity;
};

}  // namespace

int MinimizeNelderMeadHandWritten(const BoundedObjective& f, const NelderMeadSettings& settings,
                                  std::vector<double>* x) {
  if (settings.max_evaluations < 1 || x->empty()) return 0;
  for (size_t i = 0; i < x->size(); ++i) {
    (*x)[i] = std::clamp((*x)[i], settings.lower[i], settings.upper[i]);
  }
  return Search(f, settings, x).Run();
}

}  // namespace roboplace::planner::reference
