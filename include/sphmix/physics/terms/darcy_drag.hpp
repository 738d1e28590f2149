#pragma once
/// \file
/// The Darcy drag between the phases, explicit or pairwise implicit, with the lock of local
/// kicks where the drag is stiff over a step. Every pair is evaluated with the same expression
/// from both sides, so the exchange is equal and opposite and momentum is conserved to
/// round-off. Conventions (physics/terms.hpp): i soil, a water; V = m/ρ. Gather loops over
/// owned particles; halo particles take no part (the drag is local).

#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {
namespace terms {

/// Explicit or implicit treatment of the Darcy drag.
enum class DragIntegration { explicit_, implicit };

/// Whether the implicit drag locks each particle's local kick to the other phase around it
/// (DarcyDrag::split_local_kicks): always, never, or where the drag is stiff.
enum class LocalKicks { automatic, locked, pairwise };

/// Darcy drag (eq. 9, 14–16) between soil i and water a as a pair force
///   F_{i←a} = c_ia (v_a − v_i),  c_ia = V_i V_a n_a² γ_w / k · W_ia · 2/(S_i + S_a),
/// with S_i = Σ_a V_a W_ia and S_a = Σ_i V_i W_ai the kernel sums of the other phase: the
/// symmetric normalisation keeps the pair exchange equal and opposite and makes the drag
/// exact (per unit volume n²γ_w w/k) also where the support is truncated. Halo copies do not
/// take part (the drag is local, and the normalisation accounts for what is missing).
///
/// Explicit: adds the forces to the accelerations; stable for Δt < 2/β,
/// β = (n g/k)(1 + n ρ̃_f/((1 − n) ρ̃_s)). Implicit: after the explicit kick, each pair's
/// impulse J_ia = c_ia Δt (v_a* − v_i*)/(1 + Δt (C_i/m_i + C_a/m_a)), C the particle's total
/// coefficient, is exchanged; for a uniform flow this is backward Euler on the relative
/// velocity, stable for any Δt, and it reproduces Darcy's steady state exactly.
struct DarcyDrag {
  static constexpr const char* name = "Darcy drag";
  static constexpr TermHooks hooks = TermHooks::implicit_update | TermHooks::time_step_limit;
  DragIntegration integration = DragIntegration::implicit;

  explicit DarcyDrag(DragIntegration how = DragIntegration::implicit) : integration(how) {}

  template <class M>
  void accumulate(M& m) const {
    coefficients(m);
    if (integration != DragIntegration::explicit_) return;
    const auto& vs = m.soil.template get<field::Velocity>();
    const auto& vw = m.water.template get<field::Velocity>();
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      typename M::vec f = M::vec::Zero();
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const index_t a = m.soil_water[k].j;
        if (a < m.water.owned_size()) f += c_soil_[k] * (vw[a] - vs[i]);
      }
      m.soil_acc[i] += f / ms[i];
    });
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec f = M::vec::Zero();
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const index_t i = m.water_soil[k].j;
        if (i < m.soil.owned_size()) f += c_water_[k] * (vs[i] - vw[a]);
      }
      m.water_acc[a] += f / mw[a];
    });
  }

  template <class M>
  void implicit_update(M& m, typename M::scalar_type dt, std::vector<typename M::vec>& vs,
                       std::vector<typename M::vec>& vw) const {
    if (integration != DragIntegration::implicit) return;
    using vec = typename M::vec;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    impulse_factors(m, dt);
    // A particle whose normal velocity a contact has pinned in this kick is infinitely heavy
    // along that normal (1/m = 0) in the pairs it takes part in; the impulse it would get along
    // it is left for the contact to take up. The pair impulse J is the same expression from
    // both lists, so the exchange stays equal and opposite.
    using T = typename M::scalar_type;
    const bool soil_pins = m.soil_pinned.size() == std::size_t(ns);
    const bool water_pins = m.water_pinned.size() == std::size_t(na);
    if (soil_pins) m.soil_pinned_impulse.assign(std::size_t(ns), vec::Zero());
    if (water_pins) m.water_pinned_impulse.assign(std::size_t(na), vec::Zero());
    const bool any_pins = soil_pins || water_pins;  // only in the kick that follows a contact
    const vec none = vec::Zero();
    const bool lock = locks_local_kicks(m, dt);
    if (lock) split_local_kicks(m, dt, vs, vw, soil_pins, water_pins);
    auto impulse = [&](index_t k, const std::vector<double>& c, const std::vector<double>& g, index_t i, index_t a) {
      const vec d = vw[a] - vs[i];
      if (!any_pins) return vec(g[k] * d);
      const vec& ns_i = soil_pins ? m.soil_pinned[i] : none;
      const vec& nw_a = water_pins ? m.water_pinned[a] : none;
      const bool ps = ns_i != none, pw = nw_a != none;
      if (!ps && !pw) return vec(g[k] * d);
      const vec& n = ps ? ns_i : nw_a;
      const T held = T(c[k] * dt / (T(1) + dt * ((ps ? T(0) : T(rate_s_[i])) + (pw ? T(0) : T(rate_w_[a])))));
      const T dn = d.dot(n);
      return vec(held * dn * n + g[k] * (d - dn * n));
    };
    // Gather both sides from the velocities before the update, then apply. The pair's impulse
    // g_ia (v_a − v_i) has the same bits from both lists (g is), so momentum is exact.
    auto& dv_soil = m.scratch.vec_a;
    auto& dv_water = m.scratch.vec_b;
    dv_soil.resize(ns);
    dv_water.resize(na);
    parallel_for(ns, [&](index_t i) {
      vec sum = vec::Zero();
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const std::uint32_t a = j_soil_[k];
        if (a != kNotOwned) sum += impulse(k, c_soil_, g_soil_, i, std::uint32_t(a));
      }
      if (soil_pins && m.soil_pinned[i] != none) {
        const vec& n = m.soil_pinned[i];
        m.soil_pinned_impulse[i] = sum.dot(n) * n;
        sum -= m.soil_pinned_impulse[i];
      }
      // A held skeleton is infinitely heavy: 1/m_i = 0.
      dv_soil[i] = m.soil_held ? vec::Zero().eval() : vec(sum / ms[i]);
    });
    parallel_for(na, [&](index_t a) {
      vec sum = vec::Zero();
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const std::uint32_t i = j_water_[k];
        if (i != kNotOwned) sum += impulse(k, c_water_, g_water_, std::uint32_t(i), a);
      }
      if (water_pins && m.water_pinned[a] != none) {
        const vec& n = m.water_pinned[a];
        m.water_pinned_impulse[a] = -sum.dot(n) * n;
        sum += m.water_pinned_impulse[a];
      }
      dv_water[a] = -sum / mw[a];
    });
    parallel_for(
        ns, [&](index_t i) { vs[i] += dv_soil[i]; }, kParallelMinCheap);
    parallel_for(
        na, [&](index_t a) { vw[a] += dv_water[a]; }, kParallelMinCheap);
    if (lock) lock_local(m, dt, vs, vw, soil_pins, water_pins);
  }

  /// Whether an implicit update locks the local kicks (split_local_kicks): `automatic` does
  /// where the drag is stiff over the update, Δt·max_a C_a/m_a ≥ 1 (the regime in which the
  /// pairwise update alone leaks, k_leak ≥ k); below it the lock changes the paper case's
  /// figures in the fourth digit and would cost some 15–30 % of a step.
  LocalKicks local_kicks = LocalKicks::automatic;

  template <class M>
  [[nodiscard]] bool locks_local_kicks(const M& m, typename M::scalar_type dt) const {
    using T = typename M::scalar_type;
    if (local_kicks != LocalKicks::automatic) return local_kicks == LocalKicks::locked;
    const index_t na = m.water.owned_size();
    return T(dt) * parallel_max(na, T(0), [&](index_t a) { return T(rate_w_[a]); }) >= T(1);
  }

  /// The conductivity the pairwise implicit update alone would leak at the drained face of a
  /// layer:
  ///   k_leak = f n g Δt,  f = n ρ̃_f/(n ρ̃_f + (1 − n) ρ̃_s),
  /// with n the porosity, ρ̃_f, ρ̃_s the intrinsic densities and g the gravity of γ_w: next to a
  /// drained plane the ghosts' −n∇p kicks the top water row every step, and of a kick its soil
  /// neighbours do not get the pairwise update leaves the water about its share f (see
  /// split_local_kicks). The update locks the local kicks where Δt n g/k ≥ 1, i.e. for
  /// k ≤ k_leak/f (local_kicks); a contact's push on the soil rows is handled by pinning the pushed
  /// particles (Mixture::soil_pinned). Measured figures: docs/validation.md, "Low permeability".
  template <class T>
  static T leak_conductivity(T porosity, T fluid_density, T grain_density, T gravity, T dt) {
    const T f = porosity * fluid_density / (porosity * fluid_density + (T(1) - porosity) * grain_density);
    return f * porosity * gravity * dt;
  }

  // Local kicks. The pairwise update is exact for a relative velocity that is uniform over a
  // particle's neighbours. Of a kick that one particle gets and its neighbours do not, it
  // leaves the water its share f = m_a/(m_a + m_i) of the pair's mass even when the drag is
  // stiff: the soil's share is spread over all of the water particle's soil neighbours, each
  // of which the pairwise factor treats as if it were the water's only partner. Next to a
  // drained plane the ghosts' −∇p is such a kick every step, and the top rows then drain as if
  // their conductivity were k + f n g Δt (leak_conductivity).
  // So the kick that preceded this update, Δt·a (every caller kicks by the update's span times
  // the current accelerations), is split: its part that differs from the phase's own Shepard
  // average around the particle, δ = Δt (a − ⟨a⟩), is taken out before the pairwise update
  // and given back after it, locked to the other phase by the backward Euler of the two-body
  // problem of the particle against the other phase interpolated at it (Shepard weights P):
  //   λ = (1/(Δt C) + 1/m + Σ_j P_j² /m_j)⁻¹ δ,
  // λ the impulse passed on, P_j λ to neighbour j. For a single pair this is the exact
  // two-body update; a uniform kick has no local part, so uniform flows are as before;
  // momentum is exchanged in equal and opposite parts; and δ is O(Δt), so the lock vanishes
  // as Δt → 0. A pinned neighbour is infinitely heavy along its pin (its share there goes to
  // the contact), and a pinned particle's own kick is not split (its contact set it).
  template <class M, class V>
  void split_local_kicks(M& m, typename M::scalar_type dt, V& vs, V& vw, bool soil_pins, bool water_pins) const {
    using vec = typename M::vec;
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    constexpr int D = M::dim;
    cache_lock(m);
    local_s_.assign(std::size_t(D * ns), 0.0);
    local_w_.assign(std::size_t(D * na), 0.0);
    auto ls = [&](index_t i) { return Eigen::Map<vec>(local_s_.data() + D * i); };
    auto lw = [&](index_t a) { return Eigen::Map<vec>(local_w_.data() + D * a); };
    auto as = [&](index_t i) { return Eigen::Map<const vec>(local_acc_s_.data() + D * i); };
    auto aw = [&](index_t a) { return Eigen::Map<const vec>(local_acc_w_.data() + D * a); };
    if (!m.soil_held)
      parallel_for(ns, [&](index_t i) {
        if (soil_pins && m.soil_pinned[i] != vec::Zero()) return;
        ls(i) = dt * as(i);
        vs[i] -= ls(i);
      });
    parallel_for(na, [&](index_t a) {
      if (water_pins && m.water_pinned[a] != vec::Zero()) return;
      lw(a) = dt * aw(a);
      vw[a] -= lw(a);
    });
  }

  // What an evaluation fixes for the lock, computed at its first update and reused by the
  // others that follow it (velocity Verlet makes three a step, the midpoint scheme two): each
  // particle's local acceleration a − ⟨a⟩ (⟨⟩ the Shepard mean over its own phase), the Shepard
  // weights P of its pairs to the other phase, and Σ_j P_j²/m_j over them. coefficients(), run
  // by every evaluation, invalidates them.
  template <class M>
  void cache_lock(const M& m) const {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    if (lock_valid_ && lock_held_ == m.soil_held) return;
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    constexpr int D = M::dim;
    auto smooth = [&](const auto& list, const std::vector<vec>& acc, const std::vector<T>& vol, index_t own,
                      index_t i) {
      vec sum = vec::Zero();
      T wsum = T(0);
      list.for_each(i, [&](const auto& pr) {
        if (pr.j >= own) return;
        sum += vol[pr.j] * pr.w * acc[pr.j];
        wsum += vol[pr.j] * pr.w;
      });
      return wsum > T(0) ? vec(sum / wsum) : acc[i];
    };
    local_acc_s_.assign(std::size_t(D * ns), 0.0);
    local_acc_w_.resize(std::size_t(D * na));
    if (!m.soil_held)
      parallel_for(ns, [&](index_t i) {
        Eigen::Map<vec>(local_acc_s_.data() + D * i) =
            m.soil_acc[i] - smooth(m.soil_soil, m.soil_acc, m.soil_volume, ns, i);
      });
    parallel_for(na, [&](index_t a) {
      Eigen::Map<vec>(local_acc_w_.data() + D * a) =
          m.water_acc[a] - smooth(m.water_water, m.water_acc, m.water_volume, na, a);
    });
    // P of soil j at water a, V_j W_aj / S_a, stored with both lists' pairs: from the water's
    // list it weighs a's own neighbours, from the soil's list it is the share a passes to i.
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    p_soil_.resize(m.soil_water.size());
    p_water_.resize(m.water_soil.size());
    q_soil_.resize(m.soil_water.size());
    q_water_.resize(m.water_soil.size());
    beta_s_.resize(ns);
    beta_w_.resize(na);
    parallel_for(ns, [&](index_t i) {
      T beta = T(0);
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const auto& pr = m.soil_water[k];
        if (pr.j >= na) continue;
        p_soil_[k] = m.soil_volume[i] * pr.w / sum_w_[pr.j];  // P of i at water pr.j
        const T q = m.water_volume[pr.j] * pr.w / sum_s_[i];   // Q of water pr.j at i
        q_soil_[k] = q;
        beta += q * q * (T(1) / mw[pr.j]);
      }
      beta_s_[i] = beta;
    });
    parallel_for(na, [&](index_t a) {
      T beta = T(0);
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const auto& pr = m.water_soil[k];
        if (pr.j >= ns) continue;
        const T p = m.soil_volume[pr.j] * pr.w / sum_w_[a];  // P of soil pr.j at a
        p_water_[k] = p;
        q_water_[k] = m.water_volume[a] * pr.w / sum_s_[pr.j];  // Q of a at soil pr.j
        beta += p * p * (T(1) / ms[pr.j]);
      }
      beta_w_[a] = beta;
    });
    lock_valid_ = true;
    lock_held_ = m.soil_held;
    inverse_dt_ = std::numeric_limits<double>::quiet_NaN();
  }

  // The lock's impulses λ from each particle of one phase (`own`) to the other phase around it
  // (`other`); the soil and the water are the same code with the roles exchanged. inv(j) is
  // the inverse-mass operator of a neighbour j of the other phase, and special(j) says whether
  // it differs from I/m_j (a held skeleton: none; a pin: none along it). Where no neighbour is
  // special, Σ_j P_j² inv(j) = β I (cache_lock), and (d₀ I + β I)⁻¹ is kept for the span Δt;
  // elsewhere the sum is made again.
  template <class M, class List, class Inv, class Special>
  static void lock_impulses(const List& list, index_t n_own, index_t n_other, const std::vector<double>& weight,
                            const std::vector<double>& beta, const std::vector<double>& total,
                            const std::vector<typename M::scalar_type>& mass, const std::vector<double>& local,
                            std::vector<double>& inverse, bool fresh_inverse, bool any_special,
                            typename M::scalar_type dt, Inv inv, Special special, std::vector<typename M::vec>& lam) {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    using mat = typename M::mat;
    constexpr int D = M::dim;
    const mat eye = mat::Identity();
    if (fresh_inverse) inverse.resize(std::size_t(D * D * n_own));
    lam.assign(std::size_t(n_own), vec::Zero());
    parallel_for(n_own, [&](index_t a) {
      if (total[a] <= T(0)) return;
      const T d0 = T(1) / (dt * total[a]) + T(1) / mass[a];
      if (fresh_inverse) Eigen::Map<mat>(inverse.data() + D * D * a) = mat(d0 * eye + mat(beta[a] * eye)).inverse();
      const vec l(Eigen::Map<const vec>(local.data() + D * a));
      if (l == vec::Zero()) return;
      bool plain = true;
      if (any_special)
        for (index_t k = list.begin(a); k < list.end(a) && plain; ++k)
          plain = list[k].j >= n_other || !special(list[k].j);
      if (plain) {
        lam[a] = Eigen::Map<const mat>(inverse.data() + D * D * a) * l;
        return;
      }
      mat b = mat::Zero();
      for (index_t k = list.begin(a); k < list.end(a); ++k) {
        const index_t j = list[k].j;
        if (j >= n_other) continue;
        const T p = T(weight[k]);
        b += p * p * inv(j);
      }
      lam[a] = mat(d0 * eye + b).inverse() * l;
    });
  }

  template <class M, class V>
  void lock_local(M& m, typename M::scalar_type dt, V& vs, V& vw, bool soil_pins, bool water_pins) const {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    using mat = typename M::mat;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    const vec none = vec::Zero();
    const mat eye = mat::Identity();
    constexpr int D = M::dim;
    auto ls = [&](index_t i) { return vec(Eigen::Map<const vec>(local_s_.data() + D * i)); };
    auto lw = [&](index_t a) { return vec(Eigen::Map<const vec>(local_w_.data() + D * a)); };
    auto& lam_w = m.scratch.vec_a;
    auto& lam_s = m.scratch.vec_b;
    // Inverse-mass operator of an other-phase neighbour: none when held, none along a pin.
    auto inv_soil = [&](index_t i) -> mat {
      if (m.soil_held) return mat::Zero();
      if (soil_pins && m.soil_pinned[i] != none)
        return mat(eye - m.soil_pinned[i] * m.soil_pinned[i].transpose()) / ms[i];
      return eye / ms[i];
    };
    auto inv_water = [&](index_t a) -> mat {
      if (water_pins && m.water_pinned[a] != none)
        return mat(eye - m.water_pinned[a] * m.water_pinned[a].transpose()) / mw[a];
      return eye / mw[a];
    };
    // A held skeleton is infinitely heavy: every soil neighbour is then special (inv 0).
    auto special_soil = [&](index_t i) { return m.soil_held || (soil_pins && m.soil_pinned[i] != none); };
    auto special_water = [&](index_t a) { return water_pins && m.water_pinned[a] != none; };
    const bool fresh = inverse_dt_ != double(dt);
    lock_impulses<M>(m.water_soil, na, ns, p_water_, beta_w_, total_w_, mw, local_w_, inverse_w_, fresh,
                     soil_pins || m.soil_held, dt, inv_soil, special_soil, lam_w);
    lock_impulses<M>(m.soil_water, ns, na, q_soil_, beta_s_, total_s_, ms, local_s_, inverse_s_, fresh, water_pins,
                     dt, inv_water, special_water, lam_s);
    inverse_dt_ = double(dt);
    // Apply: each particle keeps its local kick less what it gave; the other phase receives its
    // share (along a pin the plate takes it up).
    parallel_for(ns, [&](index_t i) {
      vec got = vec::Zero();
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const std::uint32_t a = j_soil_[k];
        if (a != kNotOwned) got += T(p_soil_[k]) * lam_w[a];
      }
      vec dv = ls(i) - lam_s[i] / ms[i];
      if (m.soil_held) got = vec::Zero();
      if (soil_pins && m.soil_pinned[i] != none) {
        const vec& n = m.soil_pinned[i];
        m.soil_pinned_impulse[i] += got.dot(n) * n;
        got -= got.dot(n) * n;
      }
      if (!m.soil_held) vs[i] += dv + got / ms[i];
    });
    parallel_for(na, [&](index_t a) {
      vec got = vec::Zero();
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const std::uint32_t i = j_water_[k];
        if (i != kNotOwned) got += T(q_water_[k]) * lam_s[i];
      }
      vec dv = lw(a) - lam_w[a] / mw[a];
      if (water_pins && m.water_pinned[a] != none) {
        const vec& n = m.water_pinned[a];
        m.water_pinned_impulse[a] += got.dot(n) * n;
        got -= got.dot(n) * n;
      }
      vw[a] += dv + got / mw[a];
    });
  }

  /// Explicit stability limit 2/β (infinite for the implicit treatment).
  template <class M>
  typename M::scalar_type time_step_limit(const M& m) const {
    using T = typename M::scalar_type;
    if (integration == DragIntegration::implicit) return std::numeric_limits<T>::infinity();
    const auto& ns = m.soil.template get<field::Porosity>();
    T nmax = T(0);
    for (index_t i = 0; i < m.soil.owned_size(); ++i) nmax = std::max(nmax, ns[i]);
    const T rho_f = m.water_eos.reference_density();
    const T beta = nmax * m.params.gravity_for_darcy / m.params.conductivity *
                   (T(1) + nmax * rho_f / ((T(1) - nmax) * m.params.soil_grain_density));
    return T(2) / beta;
  }

 private:
  // Kernel sums S, the pair coefficients c_ia (cached per pair of both lists, computed by the
  // same expression from both sides) and the particles' totals C.
  template <class M>
  void coefficients(M& m) const {
    using T = typename M::scalar_type;
    const auto& nw = m.water.template get<field::Porosity>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    // Every entry read later is written first (the loops below, and c_ only where the other
    // particle is owned, which is also the only place it is read): no zero fill.
    sum_s_.resize(ns);
    sum_w_.resize(na);
    parallel_for(ns, [&](index_t i) {
      T s = T(0);
      m.soil_water.for_each(i, [&](const auto& pr) {
        if (pr.j < na) s += m.water_volume[pr.j] * pr.w;
      });
      sum_s_[i] = s;
    });
    parallel_for(na, [&](index_t a) {
      T s = T(0);
      m.water_soil.for_each(a, [&](const auto& pr) {
        if (pr.j < ns) s += m.soil_volume[pr.j] * pr.w;
      });
      sum_w_[a] = s;
    });
    const T gw = m.water_eos.reference_density() * m.params.gravity_for_darcy / m.params.conductivity;
    // The water particle's factor 2 γ_w/k · V_a n_a² once per particle; the pair then costs one
    // multiply chain and one division, by the same expression from both lists (the same bits).
    auto& fw = m.scratch.scalar_a;
    fw.resize(na);
    parallel_for(
        na, [&](index_t a) { fw[a] = T(2) * gw * m.water_volume[a] * nw[a] * nw[a]; }, kParallelMinCheap);
    auto coef = [&](index_t i, index_t a, T w) { return m.soil_volume[i] * fw[a] * w / (sum_s_[i] + sum_w_[a]); };
    factors_valid_ = false;
    lock_valid_ = false;
    c_soil_.resize(m.soil_water.size());
    c_water_.resize(m.water_soil.size());
    total_s_.resize(ns);
    total_w_.resize(na);
    parallel_for(ns, [&](index_t i) {
      T total = T(0);
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const auto& pr = m.soil_water[k];
        if (pr.j < na) total += (c_soil_[k] = coef(i, pr.j, pr.w));
      }
      total_s_[i] = total;
    });
    parallel_for(na, [&](index_t a) {
      T total = T(0);
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const auto& pr = m.water_soil[k];
        if (pr.j < ns) total += (c_water_[k] = coef(pr.j, a, pr.w));
      }
      total_w_[a] = total;
    });
  }

  // The pairwise implicit update over dt: the pair's relative velocity w relaxes by
  // w ← w/(1 + dt (C_i/m_i + C_a/m_a)), i.e. the impulse on the soil particle is
  // g_ia (v_a − v_i) with g_ia = c_ia dt/(1 + dt (C_i/m_i + C_a/m_a)). g depends on the
  // coefficients and dt only, so the two or three updates a step makes with the same
  // coefficients and dt (velocity Verlet: the second kick, the next step's first kick and its
  // prediction) share one computation of it and need no division per pair.
  template <class M>
  void impulse_factors(M& m, typename M::scalar_type dt) const {
    using T = typename M::scalar_type;
    if (factors_valid_ && factors_dt_ == double(dt) && factors_held_ == m.soil_held) return;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    if (ns >= kNotOwned || na >= kNotOwned)
      throw std::length_error("sphmix: DarcyDrag: the implicit update indexes particles with 32 bits; " +
                              std::to_string(ns) + " soil and " + std::to_string(na) + " water particles");
    rate_s_.resize(ns);
    rate_w_.resize(na);
    // C_i/m_i and C_a/m_a once per particle; a held skeleton is infinitely heavy (1/m_i = 0).
    parallel_for(
        ns, [&](index_t i) { rate_s_[i] = m.soil_held ? T(0) : total_s_[i] / ms[i]; }, kParallelMinCheap);
    parallel_for(
        na, [&](index_t a) { rate_w_[a] = total_w_[a] / mw[a]; }, kParallelMinCheap);
    auto factor = [&](index_t i, index_t a, T c) { return c * dt / (T(1) + dt * (rate_s_[i] + rate_w_[a])); };
    g_soil_.resize(c_soil_.size());
    g_water_.resize(c_water_.size());
    j_soil_.resize(c_soil_.size());
    j_water_.resize(c_water_.size());
    parallel_for(ns, [&](index_t i) {
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const index_t a = m.soil_water[k].j;
        j_soil_[k] = a < na ? std::uint32_t(a) : kNotOwned;
        if (a < na) g_soil_[k] = factor(i, a, c_soil_[k]);
      }
    });
    parallel_for(na, [&](index_t a) {
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const index_t i = m.water_soil[k].j;
        j_water_[k] = i < ns ? std::uint32_t(i) : kNotOwned;
        if (i < ns) g_water_[k] = factor(i, a, c_water_[k]);
      }
    });
    factors_valid_ = true;
    factors_dt_ = double(dt);
    factors_held_ = m.soil_held;
  }

  // Workspace of the current evaluation (mutable: a term is a value policy, this is scratch).
  // The impulse factors g are valid for the coefficients of the last evaluation, factors_dt_
  // and factors_held_.
  mutable std::vector<double> sum_s_, sum_w_, total_s_, total_w_, c_soil_, c_water_, rate_s_, rate_w_, g_soil_,
      g_water_;
  // The neighbour indices of the pairs again, as 4 bytes each (kNotOwned for halo
  // neighbours): the implicit update runs three times per velocity Verlet step and streams only
  // these and g, not the 24-byte pairs.
  static constexpr std::uint32_t kNotOwned = 0xffffffffu;
  mutable std::vector<std::uint32_t> j_soil_, j_water_;
  // The local kicks of the current update, Dim values a particle, and what the lock keeps of
  // an evaluation (cache_lock): local accelerations, the pairs' Shepard weights from both
  // lists, Σ P²/m per particle and the inverses (d₀ + β)⁻¹ I for the update span inverse_dt_.
  mutable std::vector<double> local_s_, local_w_, local_acc_s_, local_acc_w_, p_soil_, p_water_, q_soil_,
      q_water_, beta_s_, beta_w_, inverse_s_, inverse_w_;
  mutable bool lock_valid_ = false;
  mutable bool lock_held_ = false;
  mutable double inverse_dt_ = 0.0;
  mutable bool factors_valid_ = false;
  mutable double factors_dt_ = 0.0;
  mutable bool factors_held_ = false;
};

}  // namespace terms
}  // namespace sphmix
