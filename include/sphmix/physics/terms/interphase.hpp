#pragma once
/// \file
/// The soil–water interaction: the pore-pressure coupling here, the Darcy drag (explicit or
/// pairwise implicit) in darcy_drag.hpp, which this header includes. Every pair is evaluated
/// with the same expression from both sides, so the pair exerts equal and opposite forces and
/// momentum is conserved to round-off.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/operators/linear_fit.hpp>
#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/darcy_drag.hpp>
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

}  // namespace terms
}  // namespace sphmix
