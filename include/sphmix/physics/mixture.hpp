#pragma once
/// \file
/// Mixture: the state of a two-phase soil–water body (two superimposed particle sets) and the
/// per-evaluation workspace the force and rate terms share.
///
/// One evaluation of the rates runs `prepare_fields` (water pressure from the equation of state,
/// ghost and halo particles from the boundary handlers, neighbour cells, water porosity from the
/// soil, velocity gradients), then every term of the stepping policy adds its share to the rate
/// arrays. Rate arrays cover owned particles; fields used by neighbours cover owned + halo.

#include <sphmix/kernel/concepts.hpp>
#include <sphmix/kernel/power_weight.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/neighbour/pair_list.hpp>
#include <sphmix/operators/linear_fit.hpp>
#include <sphmix/operators/sph.hpp>
#include <sphmix/physics/fields.hpp>
#include <sphmix/physics/materials.hpp>

#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sphmix {

/// Material and numerical parameters that are not part of a constitutive law.
template <int Dim, Scalar T = double>
struct MixtureParameters {
  T soil_grain_density = T(2000);             ///< ρ̃_s [kg/m³], constant (incompressible grains)
  T conductivity = T(0.01);                   ///< hydraulic conductivity k [m/s] (Darcy: q = −(k/γ_w)∇p)
  T gravity_for_darcy = T(9.81);              ///< g in γ_w = ρ̃_f g, used by the drag law (eq. 9) [m/s²]
  T water_viscosity = T(1e-3);                ///< dynamic viscosity μ_f [Pa s]
  Vec<Dim, T> gravity = Vec<Dim, T>::Zero();  ///< body force per unit mass [m/s²]
  T spacing = T(0.5);                         ///< initial particle spacing Δd [m]
};

/// Velocity gradient L = ∇v as a 3 × 3 matrix (zero third row and column in 2-D).
template <int Dim, class T>
Mat3<T> embed3(const Mat<Dim, T>& m) {
  Mat3<T> out = Mat3<T>::Zero();
  out.template topLeftCorner<Dim, Dim>() = m;
  return out;
}

template <int Dim, Scalar T, SmoothingKernel Kernel, ConstitutiveLaw Soil, EquationOfState Water>
  requires(Kernel::dim == Dim)
struct Mixture {
  static constexpr int dim = Dim;
  using scalar_type = T;
  using kernel_type = Kernel;
  using vec = Vec<Dim, T>;
  using mat = Mat<Dim, T>;

  /// `skin`: extra search radius [m] of the cached pair lists (Verlet lists); the lists are
  /// searched again only when particles have moved by a total of more than the skin, or the
  /// halo has changed. Default: default_skin_fraction of the support radius.
  static constexpr double default_skin_fraction = 0.1;
  Mixture(Kernel w, Soil soil_law, Water water_eos, MixtureParameters<Dim, T> p)
      : kernel(w),
        soil_law(soil_law),
        water_eos(water_eos),
        params(p),
        skin(T(default_skin_fraction) * w.support_radius()),
        soil_cells(w.support_radius() + skin),
        water_cells(w.support_radius() + skin) {}

  Kernel kernel;
  Soil soil_law;
  Water water_eos;
  MixtureParameters<Dim, T> params;
  T skin;

  SoilSet<Dim, T> soil;
  WaterSet<Dim, T> water;
  T time = T(0);
  /// A held skeleton is kinematically fixed (infinitely heavy): the integrator leaves it alone
  /// and the implicit drag puts the whole exchange on the water. For verification cases such
  /// as Darcy flow through a fixed skeleton.
  bool soil_held = false;
  /// Owned particles whose normal velocity a contact has fixed in the current kick: the unit
  /// normal of the contact (zero where none), for the implicit corrections that follow the
  /// contact. They treat those particles as infinitely heavy along that normal and leave in
  /// *_pinned_impulse the momentum they would have given them along it, which the contact takes
  /// up instead (Plate adds it to its reaction). Empty outside a kick.
  std::vector<vec> soil_pinned, water_pinned;
  std::vector<vec> soil_pinned_impulse, water_pinned_impulse;

  // ---- workspace of one rate evaluation --------------------------------------------------
  CellList<Dim, T> soil_cells;
  CellList<Dim, T> water_cells;
  /// Neighbour pairs of owned targets: soil→soil, water→water, soil→water (water neighbours
  /// of soil particles), water→soil. Every term reads these instead of searching again.
  PairList<Dim, T> soil_soil, water_water, soil_water, water_soil;
  std::vector<T> soil_volume, water_volume;            ///< m/ρ, owned + halo
  std::vector<mat> soil_correction, water_correction;  ///< L_i, owned + halo
  /// Cross-phase kernel-gradient correction C_i = [Σ_a V_a ∇_i W_ia ⊗ (x_a − x_i)]⁻¹ from soil
  /// i's water neighbours (halo water included; identity where near-singular), owned + halo.
  /// The own-phase L equals it only while the two lattices coincide; once the water has moved
  /// by a fraction of Δd through the skeleton the cross moment departs from the own one by
  /// several per cent. Written by terms::PorePressureCoupling (the only term that needs it), in
  /// the same pass as its pressure fit.
  std::vector<mat> soil_cross_correction;
  std::vector<Mat3<T>> soil_vel_grad;  ///< corrected ∇v_s (3 × 3), owned
  std::vector<mat> water_vel_grad;     ///< corrected ∇v_f, owned
  std::vector<T> soil_div, water_div;  ///< corrected ∇·v, owned

  /// Workspace the terms borrow within one accumulate call (per-particle values of the current
  /// evaluation), kept here so that its capacity is reused instead of allocated every call.
  /// Contents are meaningless outside the call that filled them.
  struct Scratch {
    std::vector<T> scalar_a, scalar_b;
    std::vector<vec> vec_a, vec_b;
    std::vector<mat> mat_a;
    std::vector<char> flag_a;
  };
  Scratch scratch;
  /// The pair weight (W/W(Δd))^ϑ of the artificial stress and pressure, tabulated for this
  /// kernel and params.spacing (KernelPowerWeight); those terms prepare() it at every call, which
  /// rebuilds it only when the kernel or the spacing has changed.
  KernelPowerWeight<T> tensile_weight;

  // Rates, owned particles. Terms add to them.
  std::vector<vec> soil_acc, water_acc;
  std::vector<T> soil_drho, soil_dn, water_drho;
  std::vector<Mat3<T>> soil_dstress;

  /// Where each halo particle comes from: the owned particle it images, the orthogonal map
  /// from the source's frame to the image's (a reflection for a mirror ghost, I for a periodic
  /// image), and which wall planes made it (bit k: plane k of the ghost walls). Handlers that
  /// add halo particles record them here, in the same order, so that derived fields (kernel
  /// corrections, gradients, viscous stresses) are carried to the halo without recomputation.
  struct HaloMap {
    std::vector<index_t> source;
    std::vector<mat> rotation;
    std::vector<unsigned> planes;
    void clear() {
      source.clear();
      rotation.clear();
      planes.clear();
    }
    void add(index_t src, const mat& r, unsigned plane_bits) { set(grow(1), src, r, plane_bits); }
    /// Appends `count` entries, to be filled with set(), and returns the index of the first
    /// (the parallel counterpart of add, as ParticleSet::grow_halo is of add_halo_copy).
    index_t grow(index_t count) {
      const index_t first = source.size();
      source.resize(first + count);
      rotation.resize(first + count);
      planes.resize(first + count);
      return first;
    }
    void set(index_t k, index_t src, const mat& r, unsigned plane_bits) {
      source[k] = src;
      rotation[k] = r;
      planes[k] = plane_bits;
    }
    /// Bits of halo particle h (an index into the whole set, past the owned ones).
    [[nodiscard]] unsigned planes_of(index_t h, index_t owned) const { return h < owned ? 0u : planes[h - owned]; }
  };
  HaloMap soil_halo, water_halo;
  /// Bit k set when wall plane k (of the ghost walls making the halo) is permeable (drained).
  unsigned permeable_planes = 0;

  /// Reuse bookkeeping of the pair lists: positions and halo at the last search.
  struct SearchRecord {
    std::vector<vec> source_x, target_x;
    std::vector<index_t> halo_source;
    std::vector<unsigned> halo_planes;
    bool valid = false;
    index_t searches = 0;   ///< how many times the lists were searched
    index_t refreshes = 0;  ///< how many times they were only refreshed
  };
  SearchRecord soil_search, water_search;

  /// True when the lists built at `rec` are still complete for these positions and halo.
  bool lists_still_valid(const SearchRecord& rec, const std::vector<vec>& sources, const std::vector<vec>& targets,
                         index_t n_targets, const HaloMap& halo) const {
    if (!rec.valid || rec.source_x.size() != sources.size() || rec.target_x.size() != n_targets) return false;
    if (rec.halo_source != halo.source || rec.halo_planes != halo.planes) return false;
    const T ds =
        parallel_max(sources.size(), T(0), [&](index_t k) { return (sources[k] - rec.source_x[k]).squaredNorm(); });
    const T dt = parallel_max(n_targets, T(0), [&](index_t k) { return (targets[k] - rec.target_x[k]).squaredNorm(); });
    // A pair's distance changes by at most the sum of its two displacements.
    return std::sqrt(ds) + std::sqrt(dt) < skin;
  }

  static void record(SearchRecord& rec, const std::vector<vec>& sources, const std::vector<vec>& targets,
                     index_t n_targets, const HaloMap& halo) {
    rec.source_x = sources;
    rec.target_x.assign(targets.begin(), targets.begin() + static_cast<std::ptrdiff_t>(n_targets));
    rec.halo_source = halo.source;
    rec.halo_planes = halo.planes;
    rec.valid = true;
    ++rec.searches;
  }

  /// Forces a fresh neighbour search at the next evaluation.
  void invalidate_lists() {
    soil_search.valid = false;
    water_search.valid = false;
  }

  /// Reorders the owned particles (afterwards soil particle k is the old soil_order[k], water
  /// likewise; ParticleSet::permute) between steps, with the halo cleared. The pair lists are
  /// searched again at the next evaluation. Whatever else holds particle indices across steps
  /// must follow (SteppingPolicyWith::sort_particles does, for its handlers and terms, and
  /// drops its cached rates).
  void reorder(const std::vector<index_t>& soil_order, const std::vector<index_t>& water_order) {
    if (soil_order.size() != soil.owned_size() || water_order.size() != water.owned_size())
      throw std::invalid_argument("sphmix: Mixture::reorder: the orders list " + std::to_string(soil_order.size()) +
                                  " soil and " + std::to_string(water_order.size()) + " water particles, the mixture has " +
                                  std::to_string(soil.owned_size()) + " and " + std::to_string(water.owned_size()));
    auto check = [](const std::vector<index_t>& order, const char* phase) {
      std::vector<char> seen(order.size(), 0);
      for (index_t k : order) {
        if (k >= order.size() || seen[k])
          throw std::invalid_argument(std::string("sphmix: Mixture::reorder: the ") + phase +
                                      " order is not a permutation (index " + std::to_string(k) + ")");
        seen[k] = 1;
      }
    };
    check(soil_order, "soil");
    check(water_order, "water");
    soil.clear_halo();
    water.clear_halo();
    soil.permute(soil_order);
    water.permute(water_order);
    invalidate_lists();
  }

  /// Extends an owned-only field to the halo: scalars are copied, vectors rotated (R v),
  /// matrices transformed (R A Rᵀ).
  template <class V>
  static void extend_to_halo(std::vector<V>& f, index_t owned, const HaloMap& halo) {
    f.resize(owned + halo.source.size());
    for (std::size_t k = 0; k < halo.source.size(); ++k) {
      const V& src = f[halo.source[k]];
      if constexpr (std::is_arithmetic_v<V>) {
        f[owned + k] = src;
      } else if constexpr (V::ColsAtCompileTime == 1) {
        f[owned + k] = halo.rotation[k] * src;
      } else {
        f[owned + k] = halo.rotation[k] * src * halo.rotation[k].transpose();
      }
    }
  }

  // State at the start of the current step (owned particles), kept by the integrator; the
  // boundary handlers read it to predict contact.
  std::vector<vec> x0_soil, v0_soil, x0_water, v0_water;
  std::vector<T> rho0_soil, n0_soil, rho0_water;
  std::vector<Mat3<T>> s0_soil;
  // Rates at the start of the step and the half-step velocities (velocity Verlet).
  std::vector<vec> acc0_soil, acc0_water, v_half_soil, v_half_water;
  std::vector<T> drho0_soil, dn0_soil, drho0_water;
  std::vector<Mat3<T>> ds0_soil;
  /// The state the current rates were evaluated at (owned particles: the fields an
  /// evaluation reads that the step integrates), recorded by a velocity Verlet policy's
  /// evaluate. Its rates carry into the next step, so a checkpoint that is to continue bit for
  /// bit stores this and evaluates them again (SteppingPolicyWith::restore_cached_rates).
  struct RatesState {
    std::vector<vec> soil_velocity, water_velocity;
    std::vector<T> soil_density, soil_porosity, water_density;
    std::vector<Mat3<T>> soil_stress;
  } rates_state;
  /// How a velocity correction made by `constrain` moves the end-of-step position:
  /// Δx = drift_weight · Δt · Δv (1 for velocity Verlet, ½ for the midpoint scheme). Contact
  /// handlers predict x* = x_n + Δt[(1 − c) v_n + c v] with c = drift_weight.
  T drift_weight = T(1);

  /// Intrinsic water density ρ̃ = ρ_f / n.
  [[nodiscard]] T intrinsic_water_density(index_t a) const {
    return water.template get<field::Density>(a) / water.template get<field::Porosity>(a);
  }

  /// Recomputes pressure of owned water particles from their intrinsic density (eq. 23).
  void update_pressure() {
    auto& p = water.template get<field::Pressure>();
    parallel_for(water.owned_size(), [&](index_t a) { p[a] = water_eos.pressure(intrinsic_water_density(a)); });
  }

  /// Porosity at owned water particles: Shepard interpolation of the soil porosity (soil halo
  /// included), and 1 where no soil particle is within reach, so pure water is the same code.
  void update_water_porosity() {
    const auto& ns = soil.template get<field::Porosity>();
    auto& nw = water.template get<field::Porosity>();
    parallel_for(water.owned_size(), [&](index_t a) {
      T sum = T(0);
      T wsum = T(0);
      water_soil.for_each(a, [&](const auto& pr) {
        const T w = soil_volume[pr.j] * pr.w;
        sum += w * ns[pr.j];
        wsum += w;
      });
      nw[a] = wsum > T(0) ? sum / wsum : T(1);
    });
  }

  /// Through a drained plane that mirrors both phases, the soil ghosts continue the mixture's
  /// total stress σ′ − pI, not the effective stress alone. The water ghosts there carry −p_i
  /// (p = 0 on the plane) where a wall that holds the water gives them the hydrostatic
  /// continuation p_h of p_i; the soil ghost of source i takes the difference as well:
  ///   σ′_g = (the walls' σ′_g) − (p_h + p_i) I,
  /// with p_i the water pressure at i (fitted to its owned water neighbours), so that
  /// σ′_g − p_g is what it is through an undrained wall. Without gravity that is −2p_i I; in a
  /// hydrostatic column whose water table is the plane, p_h = −p_i and nothing changes (that
  /// rest state was consistent already). Called once the pair lists are built, before any term
  /// reads the halo's stress (the plate's ghost force included).
  /// Why: the pressure's jump p → −p across the plane is a force on the top rows of both
  /// phases, spread over them with the kernel's weights. With σ′ continued alone the skeleton's
  /// stress divergence saw no matching jump, and the centred divergence balances a force
  /// concentrated in one or two rows only with a stress that alternates row by row: below a
  /// drained plate σ′_yy alternated by ±4 kPa around −6.55 kPa at k = 1e-6 m/s, the rows crept
  /// apart in that (zero-energy) pattern, the water did not follow, and the top rows lost half
  /// their pore pressure without the water leaving (docs/validation.md, "Low permeability").
  void continue_total_stress_through_drained_planes() {
    if (permeable_planes == 0u || soil_halo.source.empty()) return;
    unsigned water_planes = 0;
    for (const unsigned bits : water_halo.planes) water_planes |= bits;
    auto& s = soil.template get<field::EffectiveStress>();
    const auto& x = soil.template get<field::Position>();
    const auto& xw = water.template get<field::Position>();
    const auto& p = water.template get<field::Pressure>();
    const index_t ns = soil.owned_size();
    const index_t nw = water.owned_size();
    parallel_for(index_t(soil_halo.source.size()), [&](index_t k) {
      const unsigned bits = soil_halo.planes[k];
      // Only where the water is mirrored as well (its ghosts then carry the flipped pressure)
      // and through an odd number of drained planes (an even number flips p back).
      if ((bits & ~water_planes) != 0u || std::popcount(bits & permeable_planes) % 2 == 0) return;
      const index_t src = soil_halo.source[k];
      // p at the source from its owned water neighbours: a first-order (weighted least-squares)
      // fit, exact for a linear pressure from one side of the plane (a Shepard mean there is
      // biased by the gradient times the offset of the neighbours' centroid); the Shepard mean
      // where the neighbours do not span the space.
      LinearFitSums<Dim, T> sums;
      soil_water.for_each(src, x, xw, [&](const auto& pr) {
        if (pr.j < nw) sums.add(water_volume[pr.j] * pr.w, p[pr.j], vec(-pr.xij));
      });
      if (!(sums.w > T(0))) return;
      vec grad;
      const T pi = linear_fit_value(sums, grad);
      // The hydrostatic continuation (MirrorWalls::hydrostatic_extrapolation's midpoint rule).
      const T gdx = params.gravity.dot(x[ns + k] - x[src]);
      const T ph = gdx == T(0) ? pi : pi + water_eos.density(pi + T(0.5) * water_eos.density(pi) * gdx) * gdx;
      s[ns + k] -= (ph + pi) * Mat3<T>::Identity();
    });
  }

  static void volumes(const auto& set, std::vector<T>& out) {
    const auto& m = set.template get<field::Mass>();
    const auto& rho = set.template get<field::Density>();
    out.resize(set.size());
    parallel_for(
        set.size(), [&](index_t i) { out[i] = m[i] / rho[i]; }, kParallelMinCheap);
  }

  /// Clears the rate arrays to the owned sizes.
  void clear_rates() {
    const index_t ns = soil.owned_size();
    const index_t nw = water.owned_size();
    parallel_fill(soil_acc, ns, vec::Zero());
    parallel_fill(soil_drho, ns, T(0));
    parallel_fill(soil_dn, ns, T(0));
    parallel_fill(soil_dstress, ns, Mat3<T>::Zero());
    parallel_fill(water_acc, nw, vec::Zero());
    parallel_fill(water_drho, nw, T(0));
  }

  /// Kernel-gradient correction matrices L (Bonet & Lok 1999) and the corrected velocity
  /// gradients and divergences of both phases, in one pass over each phase's own pairs:
  /// L_i = [Σ_j V_j ∇_i W_ij ⊗ (x_j − x_i)]⁻¹ (identity where near-singular), ∇v_i =
  /// [Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij] L_iᵀ. Exact for linear velocity fields wherever the
  /// neighbours span the space, so truncated supports do not bias the strain rate.
  void update_kinematics() {
    const auto& vs = soil.template get<field::Velocity>();
    const auto& vw = water.template get<field::Velocity>();
    const auto& xs = soil.template get<field::Position>();
    const auto& xw = water.template get<field::Position>();
    const index_t ns = soil.owned_size();
    const index_t nw = water.owned_size();
    soil_correction.resize(ns);
    water_correction.resize(nw);
    soil_vel_grad.resize(ns);
    water_vel_grad.resize(nw);
    soil_div.resize(ns);
    water_div.resize(nw);
    parallel_for(ns, [&](index_t i) {
      mat moment = mat::Zero();
      mat g = mat::Zero();
      soil_soil.for_each(i, xs, xs, [&](const auto& pr) {
        moment.noalias() -= soil_volume[pr.j] * pr.grad() * pr.xij.transpose();
        g.noalias() += soil_volume[pr.j] * (vs[pr.j] - vs[i]) * pr.grad().transpose();
      });
      soil_correction[i] = correction_from_moment(moment);
      const mat l = g * soil_correction[i].transpose();
      soil_vel_grad[i] = embed3<Dim, T>(l);
      soil_div[i] = l.trace();
    });
    parallel_for(nw, [&](index_t a) {
      mat moment = mat::Zero();
      mat g = mat::Zero();
      water_water.for_each(a, xw, xw, [&](const auto& pr) {
        moment.noalias() -= water_volume[pr.j] * pr.grad() * pr.xij.transpose();
        g.noalias() += water_volume[pr.j] * (vw[pr.j] - vw[a]) * pr.grad().transpose();
      });
      water_correction[a] = correction_from_moment(moment);
      const mat l = g * water_correction[a].transpose();
      water_vel_grad[a] = l;
      water_div[a] = l.trace();
    });
    extend_to_halo(soil_correction, ns, soil_halo);
    extend_to_halo(water_correction, nw, water_halo);
  }

  /// The correction matrix from a moment Σ V ∇W ⊗ (x_j − x_i) (with the sign that makes it ≈ I
  /// on a full support): its inverse, or the identity where it is near-singular (too few or
  /// nearly collinear neighbours).
  [[nodiscard]] static mat correction_from_moment(const mat& moment) {
    return std::abs(moment.determinant()) > T(1e-3) ? mat(moment.inverse()) : mat(mat::Identity());
  }
};

}  // namespace sphmix
