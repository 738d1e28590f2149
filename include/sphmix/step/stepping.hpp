#pragma once
/// \file
/// SteppingPolicy: a time integrator assembled at compile time from a pack of force/rate terms
/// and a pack of boundary handlers. Adding, removing or replacing one term is one edit of the
/// type list; the others do not change.
///
/// Integration is the second-order midpoint (kick–drift–kick predictor–corrector) scheme:
///   rates at t_n → half step (x, v, ρ, n, σ′ advanced by Δt/2) → rates at t_{n+½} →
///   v_{n+1} = v_n + Δt a_{n+½}, then implicit corrections (drag), then contact constraints,
///   x_{n+1} = x_n + Δt (v_n + v_{n+1})/2, ρ, n, σ′ advanced by Δt with rates at t_{n+½}.
/// Each stage evaluates: soil halo → soil cells → water porosity (from the current soil) →
/// water pressure (EOS on ρ_f/n) → water halo → water cells → volumes and kinematics → terms
/// (fold, in the listed order) → boundary measurements.

#include <sphmix/boundary/concepts.hpp>
#include <sphmix/physics/terms.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

namespace sphmix {

/// Which limit set the time step.
struct TimeStepChoice {
  double dt = 0;
  std::string binding;  ///< "coupled wave (CFL)", "viscosity", "Darcy drag (explicit)", ...
};

template <class... Handlers>
struct Boundaries {
  std::tuple<Handlers...> handlers;
  Boundaries() = default;
  explicit Boundaries(Handlers... h)
    requires(sizeof...(Handlers) > 0)
      : handlers(std::move(h)...) {}
  template <class F>
  void each(F&& f) {
    std::apply([&f](auto&... h) { (f(h), ...); }, handlers);
  }
  template <class F>
  void each(F&& f) const {
    std::apply([&f](const auto&... h) { (f(h), ...); }, handlers);
  }
};

template <class B, class... Terms>
class SteppingPolicy {
 public:
  /// CFL number C in Δt = C h / (c_u + |v|_max).
  double cfl = 0.2;

  SteppingPolicy() = default;
  explicit SteppingPolicy(B boundaries, Terms... terms) : boundaries_(std::move(boundaries)), terms_(std::move(terms)...) {}

  [[nodiscard]] B& boundaries() { return boundaries_; }
  [[nodiscard]] const B& boundaries() const { return boundaries_; }
  template <class Term>
  [[nodiscard]] Term& term() {
    return std::get<Term>(terms_);
  }

  /// One evaluation of every rate at the current state of m.
  template <class M>
  void evaluate(M& m) {
    static_assert((ForceTerm<Terms, M> && ...), "SteppingPolicy: every term must model ForceTerm (accumulate(m), name)");
    m.soil.clear_halo();
    m.water.clear_halo();
    m.soil_halo.clear();
    m.water_halo.clear();
    boundaries_.each([&](auto& h) {
      if constexpr (requires { h.soil_halo(m); }) h.soil_halo(m);
    });
    M::volumes(m.soil, m.soil_volume);
    const auto& xs = m.soil.template get<field::Position>();
    const auto& xw = m.water.template get<field::Position>();
    m.soil_cells.build(xs);
    m.soil_soil.build(m.kernel, m.soil_cells, xs, m.soil.owned_size());
    m.water_soil.build(m.kernel, m.soil_cells, xw, m.water.owned_size());
    m.update_water_porosity();
    m.update_pressure();
    boundaries_.each([&](auto& h) {
      if constexpr (requires { h.water_halo(m); }) h.water_halo(m);
    });
    M::volumes(m.water, m.water_volume);
    m.water_cells.build(xw);
    m.water_water.build(m.kernel, m.water_cells, xw, m.water.owned_size());
    m.soil_water.build(m.kernel, m.water_cells, xs, m.soil.owned_size());
    m.update_kinematics();
    m.clear_rates();
    std::apply([&m](const auto&... t) { (t.accumulate(m), ...); }, terms_);
    boundaries_.each([&](auto& h) {
      if constexpr (requires { h.after_evaluate(m); }) h.after_evaluate(m);
    });
  }

  /// The largest stable time step and the limit that binds.
  template <class M>
  [[nodiscard]] TimeStepChoice time_step(const M& m) const {
    using T = typename M::scalar_type;
    const auto& ns = m.soil.template get<field::Porosity>();
    const auto& rs = m.soil.template get<field::Density>();
    const T kf = m.water_eos.bulk_modulus();
    const T mod = m.soil_law.p_wave_modulus();
    const T rho_f0 = m.water_eos.reference_density();
    // Coupled undrained wave c_u = √((M + K_f/n)/(ρ_s + ρ_f)), the fastest signal in the
    // mixture; pure water (no soil) is bounded by c_f.
    T c = m.water_eos.sound_speed();
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const T n = ns[i];
      const T rho_mix = rs[i] + n * rho_f0;
      c = std::max(c, std::sqrt((mod + kf / n) / rho_mix));
    }
    T vmax = T(0);
    for (const auto& v : m.soil.template get<field::Velocity>()) vmax = std::max(vmax, T(v.norm()));
    for (const auto& v : m.water.template get<field::Velocity>()) vmax = std::max(vmax, T(v.norm()));
    TimeStepChoice out{double(T(cfl) * m.kernel.h() / (c + vmax)), "coupled wave (CFL)"};
    auto consider = [&out](double limit, const char* name) {
      if (limit < out.dt) out = {limit, name};
    };
    std::apply([&](const auto&... t) {
      (
          [&] {
            if constexpr (requires { t.time_step_limit(m); }) consider(double(T(0.5) * t.time_step_limit(m)), t.name);
          }(),
          ...);
    }, terms_);
    boundaries_.each([&](const auto& h) {
      if constexpr (requires { h.time_step_limit(m); }) consider(double(h.time_step_limit(m)), h.name);
    });
    return out;
  }

  /// Advances m by dt. A held skeleton (m.soil_held) keeps its positions and velocities.
  template <class M>
  void step(M& m, typename M::scalar_type dt) {
    using T = typename M::scalar_type;
    auto& soil = m.soil;
    auto& water = m.water;
    // State at t_n (owned particles).
    evaluate(m);
    const index_t ns = soil.owned_size();
    const index_t nw = water.owned_size();
    auto& xs = soil.template get<field::Position>();
    auto& vs = soil.template get<field::Velocity>();
    auto& rs = soil.template get<field::Density>();
    auto& nsp = soil.template get<field::Porosity>();
    auto& ss = soil.template get<field::EffectiveStress>();
    auto& xw = water.template get<field::Position>();
    auto& vw = water.template get<field::Velocity>();
    auto& rw = water.template get<field::Density>();
    m.x0_soil.assign(xs.begin(), xs.begin() + std::ptrdiff_t(ns));
    m.v0_soil.assign(vs.begin(), vs.begin() + std::ptrdiff_t(ns));
    m.rho0_soil.assign(rs.begin(), rs.begin() + std::ptrdiff_t(ns));
    m.n0_soil.assign(nsp.begin(), nsp.begin() + std::ptrdiff_t(ns));
    m.s0_soil.assign(ss.begin(), ss.begin() + std::ptrdiff_t(ns));
    m.x0_water.assign(xw.begin(), xw.begin() + std::ptrdiff_t(nw));
    m.v0_water.assign(vw.begin(), vw.begin() + std::ptrdiff_t(nw));
    m.rho0_water.assign(rw.begin(), rw.begin() + std::ptrdiff_t(nw));

    // Predictor to t_{n+½}.
    const T half = T(0.5) * dt;
    advance_rates(m, half);
    kick(m, half);
    parallel_for(ns, [&](index_t i) { xs[i] = m.x0_soil[i] + half * m.v0_soil[i]; });
    parallel_for(nw, [&](index_t a) { xw[a] = m.x0_water[a] + half * m.v0_water[a]; });
    m.time += half;
    soil.clear_halo();
    water.clear_halo();

    // Corrector from t_n with the rates at t_{n+½}.
    evaluate(m);
    advance_rates(m, dt);
    for (index_t i = 0; i < ns; ++i) vs[i] = m.v0_soil[i];
    for (index_t a = 0; a < nw; ++a) vw[a] = m.v0_water[a];
    kick(m, dt);
    boundaries_.each([&](auto& h) {
      if constexpr (requires { h.constrain(m, dt); }) h.constrain(m, dt);
    });
    parallel_for(ns, [&](index_t i) { xs[i] = m.x0_soil[i] + half * (m.v0_soil[i] + vs[i]); });
    parallel_for(nw, [&](index_t a) { xw[a] = m.x0_water[a] + half * (m.v0_water[a] + vw[a]); });
    m.time += half;
    soil.clear_halo();
    water.clear_halo();
    boundaries_.each([&](auto& h) {
      if constexpr (requires { h.after_step(m, dt); }) h.after_step(m, dt);
    });
  }

 private:
  // v += dt·a, then the implicit corrections of every term that has one.
  template <class M>
  void kick(M& m, typename M::scalar_type dt) {
    auto& vs = m.soil.template get<field::Velocity>();
    auto& vw = m.water.template get<field::Velocity>();
    const index_t ns = m.soil.owned_size();
    const index_t nw = m.water.owned_size();
    if (!m.soil_held) parallel_for(ns, [&](index_t i) { vs[i] += dt * m.soil_acc[i]; });
    parallel_for(nw, [&](index_t a) { vw[a] += dt * m.water_acc[a]; });
    vs.resize(ns);  // halo velocities are not integrated
    vw.resize(nw);
    std::apply([&](const auto&... t) {
      (
          [&] {
            if constexpr (requires { t.implicit_update(m, dt, vs, vw); }) t.implicit_update(m, dt, vs, vw);
          }(),
          ...);
    }, terms_);
    // Keep the column sizes of the set consistent (the halo was dropped above).
    m.soil.clear_halo();
    m.water.clear_halo();
  }

  // ρ, n, σ′ ← values at t_n + dt·rate.
  template <class M>
  void advance_rates(M& m, typename M::scalar_type dt) {
    auto& rs = m.soil.template get<field::Density>();
    auto& nsp = m.soil.template get<field::Porosity>();
    auto& ss = m.soil.template get<field::EffectiveStress>();
    auto& rw = m.water.template get<field::Density>();
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      rs[i] = m.rho0_soil[i] + dt * m.soil_drho[i];
      nsp[i] = m.n0_soil[i] + dt * m.soil_dn[i];
      ss[i] = m.s0_soil[i] + dt * m.soil_dstress[i];
    });
    parallel_for(m.water.owned_size(), [&](index_t a) { rw[a] = m.rho0_water[a] + dt * m.water_drho[a]; });
  }

  B boundaries_;
  std::tuple<Terms...> terms_;
};

}  // namespace sphmix
