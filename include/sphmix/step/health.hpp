#pragma once
/// \file
/// Blow-up detection for a mixture run: a check, cheap enough for every step, that every field
/// of every owned particle of both phases is finite, that no particle has left the domain, and
/// that the stable time step has not collapsed. The first problem found is reported with the
/// phase, the particle (index and global id), the field, the time and the step.
///
/// Cost: one pass over the owned particles' columns (about 25 numbers a particle), no
/// allocation; the time-step part needs the caller's current stability limit (for example
/// SteppingPolicyWith::time_step, one more pass). Both are small next to the two rate
/// evaluations of a step.

#include <sphmix/physics/mixture.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace sphmix {

/// What the health check compares against.
template <int Dim, class T = double>
struct HealthCriteria {
  /// Particles must stay in the box [lo − margin, hi + margin] (the domain, enlarged by e.g.
  /// the kernel support: a particle that far beyond a wall no longer sees its ghosts).
  Vec<Dim, T> lo = Vec<Dim, T>::Constant(-std::numeric_limits<T>::infinity());
  Vec<Dim, T> hi = Vec<Dim, T>::Constant(std::numeric_limits<T>::infinity());
  T margin = T(0);
  /// The stability limit at the start of the run and the fraction of it below which the limit
  /// counts as collapsed (0 disables the check).
  double initial_dt = 0;
  double min_dt_fraction = 0;
};

/// One problem found by check_health.
struct HealthProblem {
  enum class Kind { not_finite, outside_domain, dt_collapse };
  Kind kind = Kind::not_finite;
  std::string phase;      ///< "soil" or "water" ("" when no particle is involved)
  std::size_t index = 0;  ///< owned index of the particle
  std::uint64_t global_id = 0;
  std::string field;   ///< field label ("position", "pressure", ...) or "time step"
  std::string value;   ///< the offending value as text
  std::string detail;  ///< the bound it broke
  double time = 0;     ///< simulated time of the state checked [s]
  long step = 0;       ///< steps completed when checked

  [[nodiscard]] std::string message() const {
    std::ostringstream os;
    os.precision(10);
    os << "at t = " << time << " s (step " << step << "): ";
    if (!phase.empty()) os << phase << " particle " << index << " (global id " << global_id << "): ";
    os << field << " = " << value << " " << detail;
    return os.str();
  }
};

/// A run stopped by check_health; problem() says where and what.
class BlowUpError : public std::runtime_error {
 public:
  explicit BlowUpError(HealthProblem p) : std::runtime_error("blow-up " + p.message()), problem_(std::move(p)) {}
  [[nodiscard]] const HealthProblem& problem() const noexcept { return problem_; }

 private:
  HealthProblem problem_;
};

namespace detail::health {

template <class V>
bool finite(const V& v) {
  if constexpr (std::is_floating_point_v<V>) {
    return std::isfinite(v);
  } else if constexpr (std::is_arithmetic_v<V>) {
    return true;  // integers (global ids) cannot be non-finite
  } else {
    return v.allFinite();
  }
}

template <class V>
std::string text(const V& v) {
  std::ostringstream os;
  os.precision(10);
  if constexpr (std::is_arithmetic_v<V>) {
    os << v;
  } else {
    os << "(";
    for (Eigen::Index k = 0; k < v.size(); ++k) os << (k ? ", " : "") << v.data()[k];
    os << ")";
  }
  return os.str();
}

template <class Set>
std::optional<HealthProblem> check_set(const Set& set, std::string_view phase,
                                       const HealthCriteria<Set::dim, typename Set::scalar_type>& c) {
  using T = typename Set::scalar_type;
  const std::size_t n = set.owned_size();
  const auto& ids = set.template get<field::GlobalId>();
  std::optional<HealthProblem> found;
  auto report = [&](std::size_t i, std::string field, std::string value, std::string why,
                    HealthProblem::Kind kind = HealthProblem::Kind::not_finite) {
    HealthProblem p;
    p.kind = kind;
    p.phase = std::string(phase);
    p.index = i;
    p.global_id = static_cast<std::uint64_t>(ids[i]);
    p.field = std::move(field);
    p.value = std::move(value);
    p.detail = std::move(why);
    found = std::move(p);
  };
  // Fields in tag order; within a field the first bad particle. Position first, so a NaN
  // position is named as such rather than as the NaN density it causes.
  const auto& x = set.template get<field::Position>();
  for (std::size_t i = 0; i < n && !found; ++i) {
    if (!x[i].allFinite()) report(i, field::Position::label, text(x[i]), "is not finite");
  }
  set.for_each_field([&](auto tag, const auto& column) {
    if (found) return;
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(column[i])) {
        report(i, decltype(tag)::label, text(column[i]), "is not finite");
        return;
      }
    }
  });
  if (found) return found;
  const Vec<Set::dim, T> lo = c.lo.array() - c.margin;
  const Vec<Set::dim, T> hi = c.hi.array() + c.margin;
  for (std::size_t i = 0; i < n; ++i) {
    if ((x[i].array() < lo.array()).any() || (x[i].array() > hi.array()).any()) {
      std::ostringstream why;
      why.precision(10);
      why << "is outside the domain [" << text(c.lo) << ", " << text(c.hi) << "] enlarged by " << c.margin << " m";
      report(i, field::Position::label, text(x[i]), why.str(), HealthProblem::Kind::outside_domain);
      return found;
    }
  }
  return found;
}

}  // namespace detail::health

/// The first problem in the state of `m` after `step` steps, or nothing. `dt_limit` is the
/// current stability limit (not checked when absent or when c.min_dt_fraction is 0); when it
/// has collapsed the fastest particle is named, since its speed usually drives the limit down.
template <class M>
std::optional<HealthProblem> check_health(const M& m, const HealthCriteria<M::dim, typename M::scalar_type>& c,
                                          long step, std::optional<double> dt_limit = std::nullopt) {
  std::optional<HealthProblem> p = detail::health::check_set(m.soil, "soil", c);
  if (!p) p = detail::health::check_set(m.water, "water", c);
  if (!p && !std::isfinite(double(m.time))) {
    p = HealthProblem{};
    p->field = "time";
    p->value = detail::health::text(m.time);
    p->detail = "is not finite";
  }
  if (!p && dt_limit && c.min_dt_fraction > 0 && !(*dt_limit >= c.min_dt_fraction * c.initial_dt)) {
    HealthProblem q;
    q.kind = HealthProblem::Kind::dt_collapse;
    q.field = "stable time step";
    q.value = detail::health::text(*dt_limit) + " s";
    std::ostringstream why;
    why.precision(10);
    why << "collapsed below " << c.min_dt_fraction << " of its initial " << c.initial_dt << " s";
    // The fastest particle, named in the detail.
    double vmax = -1;
    std::string who;
    auto scan = [&](const auto& set, std::string_view phase) {
      const auto& v = set.template get<field::Velocity>();
      const auto& ids = set.template get<field::GlobalId>();
      for (std::size_t i = 0; i < set.owned_size(); ++i) {
        if (double(v[i].norm()) > vmax) {
          vmax = double(v[i].norm());
          who = std::string(phase) + " particle " + std::to_string(i) + " (global id " + std::to_string(ids[i]) + ")";
        }
      }
    };
    scan(m.soil, "soil");
    scan(m.water, "water");
    if (vmax >= 0) why << "; fastest: " << who << ", |v| = " << vmax << " m/s";
    q.detail = why.str();
    p = std::move(q);
  }
  if (p) {
    p->time = double(m.time);
    p->step = step;
  }
  return p;
}

/// check_health, throwing BlowUpError on a problem.
template <class M>
void require_healthy(const M& m, const HealthCriteria<M::dim, typename M::scalar_type>& c, long step,
                     std::optional<double> dt_limit = std::nullopt) {
  if (auto p = check_health(m, c, step, dt_limit)) throw BlowUpError(std::move(*p));
}

}  // namespace sphmix
