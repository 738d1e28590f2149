#pragma once
/// \file
/// The soil–water interaction: pore-pressure coupling and Darcy drag (explicit or pairwise
/// implicit). Every pair is evaluated with the same expression from both sides, so the pair
/// exerts equal and opposite forces and momentum is conserved to round-off.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/operators/linear_fit.hpp>
#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {
namespace terms {

/// Pore-pressure interaction between the phases as one soil–water pair force,
///   F_{i←a} = −(1 − n_i) V_i V_a (p_a − p̄_i) C_i ∇_i W_ia,  F_{a←i} = −F_{i←a},
/// with the soil's cross-phase correction C_i (Mixture::soil_cross_correction) and p̄_i the water
/// pressure at soil particle i from a first-order (kernel-weighted least-squares) fit of its
/// water neighbours. Summed at a soil particle it is −(1 − n)∇p (eq. 14, second term); summed
/// at a water particle it is the local reaction +(1 − n)∇p, so that with
/// WaterPressureGradient's −∇p the water feels −n∇p, as eq. 8's −∇(np) + p∇n does. Both are
/// exact for a linear pressure wherever the lattices are uniform, whatever their offset (C_a
/// then equals C_i; the own-phase L did not: the flux of a seeping column fell as the water
/// moved through the skeleton). C_i alone rather than ½(C_i + C_a): the soil side stays exact
/// where the water's soil support is truncated (a free drained side, the soil's edge), where
/// C_a is far from C_i and the average misjudged the soil's force (Mandel's undrained
/// pressure 5.3 % of p₀ off instead of 4.0 %). The pair is each other's reaction: momentum is
/// conserved exactly.
struct PorePressureCoupling {
  static constexpr const char* name = "pore pressure coupling";
  static constexpr TermHooks hooks = TermHooks::none;
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    using mat = typename M::mat;
    const auto& ns = m.soil.template get<field::Porosity>();
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const auto& p = m.water.template get<field::Pressure>();
    const auto& xs = m.soil.template get<field::Position>();
    const auto& xw = m.water.template get<field::Position>();
    // Water pressure at the soil particles, so that the pair force is written in difference
    // form, p_a − p̄_i: it then vanishes exactly for a uniform pressure whatever the offset
    // between the two lattices. (Without it, Σ_a V_a ∇W_ia — the gradient of the water's
    // kernel sum at i, which oscillates with the relative offset of the phases — times p acts
    // as a spurious interphase force of order p·0.1/Δd, growing with resolution.) First order,
    // p̄_i = p̂ − ĝ·r̂ (weights V_a W_ia; r = x_a − x_i, r̂ and p̂ their weighted means, ĝ the
    // weighted least-squares gradient), so that p_a − p̄_i is ∇p·(x_a − x_i) for a linear p:
    // a Shepard p̄_i is off by ∇p·r̂, which is not zero once the lattices are offset and which
    // the corrected gradient turns into a force. Shepard where the neighbours do not span the
    // space (nearly collinear or too few).
    const index_t ns_owned = m.soil.owned_size();
    const T rho0 = m.water_eos.reference_density();
    std::vector<T>& pbar = pbar_;
    pbar.assign(ns_owned, T(0));
    // The fitted gradient, for soil ghosts through planes the water does not see (below);
    // hydrostatic where there is no fit.
    auto& gbar = m.scratch.vec_a;
    gbar.assign(ns_owned, vec(rho0 * m.params.gravity));
    // The cross-phase correction C_i (Mixture::soil_cross_correction) comes out of the same
    // pass over i's water neighbours: its moment Σ_a V_a ∇_i W_ia ⊗ (x_a − x_i) = −Σ_a V_a f_ia
    // x_ia ⊗ x_ia is the fit's second moment with the weight f instead of W.
    m.soil_cross_correction.resize(ns_owned);
    // −(1 − n_i) V_i once per soil particle (owned and halo), the leading factors of the pair
    // force, evaluated in the same order as in the full product: the same bits.
    auto& solid = m.scratch.scalar_a;
    solid.resize(m.soil.size());
    parallel_for(
        m.soil.size(), [&](index_t i) { solid[i] = -(T(1) - ns[i]) * m.soil_volume[i]; }, kParallelMinCheap);
    parallel_for(ns_owned, [&](index_t i) {
      // The sums two at a time, packed: (Σw, Σwp), (r, pr) per axis and (rr, moment) per entry
      // of the moments' upper triangles (6 of 9 in 3-D, mirrored below; x_r x_c = x_c x_r, so
      // the same bits as full products). The moment takes −vf xx as an addition, the same bits
      // as subtracting vf xx. Ten packed sums fit the registers; held as separate scalars
      // and matrices they do not, and go through the stack at every pair.
      using pack = Eigen::Array<T, 2, 1>;
      constexpr int D = M::dim;
      constexpr int nq = D * (D + 1) / 2;
      pack sums = pack::Zero();
      pack rp[D], mm[nq];
      for (int r = 0; r < D; ++r) rp[r] = pack::Zero();
      for (int q = 0; q < nq; ++q) mm[q] = pack::Zero();
      m.soil_water.for_each(i, xs, xw, [&](const auto& pr) {
        const T va = m.water_volume[pr.j];
        const T w = va * pr.w;
        const T wp = w * p[pr.j];
        const T vf = va * pr.f;
        const pack wwp(w, wp);
        const pack wvf(w, -vf);
        sums += wwp;
        for (int r = 0; r < D; ++r) rp[r] -= wwp * pr.xij[r];
        int q = 0;
        for (int r = 0; r < D; ++r) {
          for (int c = r; c < D; ++c) mm[q++] += wvf * (pr.xij[r] * pr.xij[c]);
        }
      });
      const T wsum = sums[0], psum = sums[1];
      vec rsum, prsum;
      for (int r = 0; r < D; ++r) {
        rsum[r] = rp[r][0];
        prsum[r] = rp[r][1];
      }
      mat rrsum, moment;
      int q = 0;
      for (int r = 0; r < D; ++r) {
        for (int c = r; c < D; ++c, ++q) {
          rrsum(r, c) = rrsum(c, r) = mm[q][0];
          moment(r, c) = moment(c, r) = mm[q][1];
        }
      }
      const mat ci = M::correction_from_moment(moment);
      m.soil_cross_correction[i] = ci;
      pbar[i] = linear_fit_value<D, T>(wsum, psum, rsum, prsum, rrsum, gbar[i]);
      // The soil side of the exchange, while i's row is in cache: the same pair forces with C_i
      // and the soil factors taken out of the sum (one matrix product per particle instead of
      // per pair); it differs from Σ pair(i, a) by rounding only, so the exchange is
      // antisymmetric to round-off.
      vec f = vec::Zero();
      const T pi = pbar[i];
      m.soil_water.for_each(i, xs, xw,
                            [&](const auto& pr) { f += (m.water_volume[pr.j] * (p[pr.j] - pi) * pr.f) * pr.xij; });
      m.soil_acc[i] -= ((T(1) - ns[i]) * m.soil_volume[i] / ms[i]) * (ci * f);
    });
    // Soil ghosts see the water ghosts' pressure field: the same hydrostatic extrapolation,
    // and a sign change through each drained (permeable) wall. Through a plane that mirrors
    // the soil only (no water ghost carries its bit: the water there is real and flows
    // through, e.g. a screen over a reservoir), the pressure continues linearly with the
    // source's fitted gradient instead: a hydrostatic shift there leaves out the seepage
    // gradient, γ_w i per unit length, and the water next to the plane is pushed by it.
    unsigned water_planes = 0;
    for (const unsigned bits : m.water_halo.planes) water_planes |= bits;
    pbar.resize(m.soil.size());
    parallel_for(m.soil_halo.source.size(), [&](index_t k) {
      const index_t g = ns_owned + k;
      const index_t src = m.soil_halo.source[k];
      const int flips = std::popcount(m.soil_halo.planes[k] & m.permeable_planes);
      // Periodic images (no wall plane) are the same water: no extrapolation. Through a
      // drained wall the water ghosts take −p (no hydrostatic shift), so the same here.
      // The shift is MirrorWalls::hydrostatic_extrapolation's: dp = ρ̃(p) g·dx by the midpoint
      // rule, with the compressed water's density (ρ̃₀ made it 1 % short at 10 m depth).
      const bool shifted = m.soil_halo.planes[k] != 0 && flips == 0;
      const bool soil_only = (m.soil_halo.planes[k] & ~water_planes) != 0u;
      T base = pbar[src];
      if (shifted && soil_only) {
        base += gbar[src].dot(xs[g] - xs[src]);
      } else if (shifted) {
        const T gdx = m.params.gravity.dot(xs[g] - xs[src]);
        base += m.water_eos.density(base + T(0.5) * m.water_eos.density(base) * gdx) * gdx;
      }
      pbar[g] = (flips % 2 == 0) ? base : -base;
    });
    // Pair force on soil i from water a, written once and used from both sides.
    // ∇_i W_ia from the soil side is −∇_a W_ai from the water side, exactly (negation).
    M::extend_to_halo(m.soil_cross_correction, ns_owned, m.soil_halo);
    auto pair = [&](index_t i, index_t a, const typename M::vec& grad_ia) {
      const vec g = m.soil_cross_correction[i] * grad_ia;
      return vec(solid[i] * m.water_volume[a] * (p[a] - pbar[i]) * g);
    };
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec f = M::vec::Zero();
      m.water_soil.for_each(a, xw, xs, [&](const auto& pr) { f -= pair(pr.j, a, typename M::vec(-pr.grad())); });
      m.water_acc[a] += f / mw[a];
    });
    // Water ghosts made through a plane that makes no soil ghost (a drained free surface of
    // the skeleton, where only the water is mirrored: Mandel's side, the step load's top) are
    // not material: the pair force a soil particle takes from one is half of an interphase
    // exchange whose other half was lost with the ghost, a net force on the mixture. Its
    // reaction goes to the ghost's source, so that the exchange stays internal and the mixture
    // feels −∇p from the water pressure term alone. Measured in Mandel's problem (Δd = 0.25 m,
    // at the end of the 0.75 s ramp): the lost reactions pulled the strip outward by 0.036 p₀b
    // at k = 2e-3 m/s and, in the undrained limit (k = 2e-7), by 0.23 / 0.29 / 0.42 p₀b at
    // CFL 0.4 / 0.25 / 0.1 (with the pressure of the water next to the side), a tensile total
    // σ_xx of that size in the interior instead of 0 and a centre pressure 12–20 % of p₀ low,
    // lower the smaller Δt; with the reaction kept, the undrained centre is 4.3–4.9 % low at
    // all three (the rest is the soil's artificial stress at the free side) and the net
    // interphase force over the strip ≤ 15 N/m instead of 570–1050. Through planes that mirror
    // both phases the soil and water ghosts' pairs balance and are left alone. Serial (a
    // scatter onto the sources), and only when such ghosts exist.
    unsigned soil_planes = 0;
    for (const unsigned bits : m.soil_halo.planes) soil_planes |= bits;
    const index_t nw_owned = m.water.owned_size();
    bool water_only = false;
    for (const unsigned bits : m.water_halo.planes) water_only = water_only || (bits & ~soil_planes) != 0u;
    if (water_only) {
      for (index_t i = 0; i < ns_owned; ++i) {
        m.soil_water.for_each(i, xs, xw, [&](const auto& pr) {
          const index_t g = pr.j;
          if (g < nw_owned || !(m.water_halo.planes[g - nw_owned] & ~soil_planes)) return;
          const index_t src = m.water_halo.source[g - nw_owned];
          m.water_acc[src] -= pair(i, g, typename M::vec(pr.grad())) / mw[src];
        });
      }
    }
  }

 private:
  mutable std::vector<double> pbar_;  // scratch of the current evaluation
};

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
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    constexpr int D = M::dim;
    local_s_.assign(std::size_t(D * ns), 0.0);
    local_w_.assign(std::size_t(D * na), 0.0);
    auto ls = [&](index_t i) { return Eigen::Map<vec>(local_s_.data() + D * i); };
    auto lw = [&](index_t a) { return Eigen::Map<vec>(local_w_.data() + D * a); };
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
    if (!m.soil_held)
      parallel_for(ns, [&](index_t i) {
        if (soil_pins && m.soil_pinned[i] != vec::Zero()) return;
        ls(i) = dt * (m.soil_acc[i] - smooth(m.soil_soil, m.soil_acc, m.soil_volume, ns, i));
        vs[i] -= ls(i);
      });
    parallel_for(na, [&](index_t a) {
      if (water_pins && m.water_pinned[a] != vec::Zero()) return;
      lw(a) = dt * (m.water_acc[a] - smooth(m.water_water, m.water_acc, m.water_volume, na, a));
      vw[a] -= lw(a);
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
    // Impulses λ from each particle to the other phase around it (P the Shepard weights).
    lam_w.assign(std::size_t(na), vec::Zero());
    lam_s.assign(std::size_t(ns), vec::Zero());
    parallel_for(na, [&](index_t a) {
      if (lw(a) == none || total_w_[a] <= T(0)) return;
      mat b = mat::Zero();
      m.water_soil.for_each(a, [&](const auto& pr) {
        if (pr.j >= ns) return;
        const T p = m.soil_volume[pr.j] * pr.w / sum_w_[a];
        b += p * p * inv_soil(pr.j);
      });
      const T d0 = T(1) / (dt * total_w_[a]) + T(1) / mw[a];
      lam_w[a] = mat(d0 * eye + b).inverse() * lw(a);
    });
    parallel_for(ns, [&](index_t i) {
      if (ls(i) == none || total_s_[i] <= T(0)) return;
      mat b = mat::Zero();
      m.soil_water.for_each(i, [&](const auto& pr) {
        if (pr.j >= na) return;
        const T q = m.water_volume[pr.j] * pr.w / sum_s_[i];
        b += q * q * inv_water(pr.j);
      });
      const T d0 = T(1) / (dt * total_s_[i]) + T(1) / ms[i];
      lam_s[i] = mat(d0 * eye + b).inverse() * ls(i);
    });
    // Apply: each particle keeps its local kick less what it gave; the other phase receives its
    // share (along a pin the plate takes it up).
    parallel_for(ns, [&](index_t i) {
      vec got = vec::Zero();
      m.soil_water.for_each(i, [&](const auto& pr) {
        if (pr.j >= na) return;
        const T p = m.soil_volume[i] * pr.w / sum_w_[pr.j];
        got += p * lam_w[pr.j];
      });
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
      m.water_soil.for_each(a, [&](const auto& pr) {
        if (pr.j >= ns) return;
        const T q = m.water_volume[a] * pr.w / sum_s_[pr.j];
        got += q * lam_s[pr.j];
      });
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
  // The local kicks of the current update, Dim values a particle.
  mutable std::vector<double> local_s_, local_w_;
  mutable bool factors_valid_ = false;
  mutable double factors_dt_ = 0.0;
  mutable bool factors_held_ = false;
};

}  // namespace terms
}  // namespace sphmix
