#pragma once
/// \file
/// The geostatic rest state of a saturated layer under gravity (physics.md §4, "Hydrostatic /
/// geostatic"): hydrostatic pore pressure below the water table, the effective stress that
/// carries the rest of the weight, and the water densities and masses that make the discrete
/// model hold it. A layer started stress-free under gravity instead consolidates under its own
/// weight, and that settlement and excess pressure swamp any applied load's response.
///
/// Heights are measured upwards, against gravity (along −g/|g|; along the last axis, y in 2-D
/// and z in 3-D, when there is no gravity). Signs as in physics/fields.hpp: σ′ tension
/// positive, p compression positive.
///
/// The state, with z = water_table − y the depth below the water table and d = surface − y the
/// depth below the soil surface:
///  - water: Tait's equation on the intrinsic density, p = B[(ρ̃/ρ̃₀)⁷ − 1], B = ρ̃₀c_f²/7, at
///    rest when dp/dz = ρ̃(p) g, which integrates to p(z) = B[(1 + 6ρ̃₀gz/(7B))^{7/6} − 1]
///    (≈ γ_w z, γ_w = ρ̃₀g; 0.5 % above it at 10 m for c_f = 97.5 m/s); each water particle gets
///    ρ_f = n ρ̃(p), so that the pressure the mixture computes from it is p(z);
///  - skeleton: at rest ∂σ′_v/∂y = (1 − n)(ρ̃_s g + ∂p/∂y), zero at the surface, so
///    σ′_v = −(1 − n)[ρ̃_s g d − (p(y) − p(surface))] ≈ −γ′ d, γ′ = (1 − n)(ρ̃_s − ρ̃_f) g
///    (for a uniform porosity n, the particle's own); every horizontal normal stress is
///    K₀ σ′_v, K₀ = ν/(1 − ν) (no lateral strain; in plane strain σ′_zz is horizontal too):
///    σ′ = K₀σ′_v I + (1 − K₀)σ′_v ûûᵀ, û the upward unit vector.
///
/// What a top boundary carries: the layer's weight rests on the base (its ghost walls), not on
/// the top. A drained plate on the surface of a layer in this state measures no stress (its
/// ghosts mirror the geostatic stress of the top row, hydrostatically shifted), so a servo
/// plate's target is the applied load only, from zero; the load's response is the change from
/// this state (excess pore pressure p − p(z), settlement from the rest position).

#include <sphmix/physics/materials.hpp>
#include <sphmix/physics/mixture.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphmix {

/// Where a saturated layer's water table and soil surface are, and its earth pressure at rest.
struct GeostaticLayer {
  double surface = 0;      ///< height of the soil surface (the top of the skeleton) [m]
  double water_table = 0;  ///< height of the water table, p = 0 [m]; ≥ surface (saturated)
  /// σ′_h/σ′_v; NaN (default): ν/(1 − ν) of the soil's elastic law.
  double k0 = std::numeric_limits<double>::quiet_NaN();
};

/// Hydrostatic pressure of Tait water at `depth` below the water table under gravity `g`
/// (downward magnitude): p = B[(1 + 6ρ̃₀g·depth/(7B))^{7/6} − 1]; 0 above the table or
/// without gravity.
template <Scalar T>
T tait_hydrostatic_pressure(const TaitWater<T>& water, T g, T depth) {
  if (!(depth > T(0)) || g == T(0)) return T(0);
  const T b = water.bulk_modulus() / T(TaitWater<T>::exponent);
  const T e = T(TaitWater<T>::exponent);
  return b * (std::pow(T(1) + (e - T(1)) * water.reference_density() * g * depth / (e * b), e / (e - T(1))) - T(1));
}

/// The geostatic rest state of a saturated layer, as functions of the height: from the
/// materials (Tait water, grain density), gravity and the layer's geometry. See the file
/// comment for the formulas.
template <Scalar T = double>
class GeostaticProfile {
 public:
  /// `g`: downward magnitude of gravity [m/s²]; `k0`: σ′_h/σ′_v (finite, ≥ 0).
  GeostaticProfile(const TaitWater<T>& water, T grain_density, T g, const GeostaticLayer& layer, T k0)
      : water_(water), grain_density_(grain_density), g_(g), layer_(layer), k0_(k0) {
    if (!(layer.water_table >= layer.surface))
      throw std::invalid_argument("GeostaticProfile: the water table must not be below the soil surface (saturated)");
    if (!(k0 >= T(0)) || !std::isfinite(k0)) throw std::invalid_argument("GeostaticProfile: K0 must be finite and >= 0");
    if (!(g >= T(0)) || !(grain_density > T(0)))
      throw std::invalid_argument("GeostaticProfile: need g >= 0 and a positive grain density");
  }

  /// Pore pressure at height y.
  [[nodiscard]] T pressure(T y) const { return tait_hydrostatic_pressure(water_, g_, T(layer_.water_table) - y); }
  /// Intrinsic water density ρ̃(p(y)).
  [[nodiscard]] T water_density(T y) const { return water_.density(pressure(y)); }
  /// Vertical effective stress at height y in soil of porosity n (tension positive, ≤ 0 below
  /// the surface; 0 above it).
  [[nodiscard]] T vertical_effective_stress(T y, T n) const {
    const T d = T(layer_.surface) - y;
    if (!(d > T(0))) return T(0);
    return -(T(1) - n) * (grain_density_ * g_ * d - (pressure(y) - pressure(T(layer_.surface))));
  }
  /// The effective stress tensor at height y in soil of porosity n, `up` the upward unit
  /// vector (3 components; the model's axes): K₀σ′_v I + (1 − K₀)σ′_v ûûᵀ.
  [[nodiscard]] Mat3<T> effective_stress(T y, T n, const Vec<3, T>& up) const {
    const T sv = vertical_effective_stress(y, n);
    Mat3<T> s = Mat3<T>::Identity() * (k0_ * sv);
    int axis = -1;  // the axis `up` lies along, if it does: σ′_v set exactly there
    for (int d = 0; d < 3; ++d)
      if (up[d] != T(0)) axis = (axis == -1 && std::abs(up[d]) == T(1)) ? d : -2;
    if (axis >= 0) {
      s(axis, axis) = sv;
    } else {
      s += (sv - k0_ * sv) * (up * up.transpose());
    }
    return s;
  }
  [[nodiscard]] T k0() const { return k0_; }
  [[nodiscard]] T gravity() const { return g_; }
  [[nodiscard]] const GeostaticLayer& layer() const { return layer_; }
  [[nodiscard]] const TaitWater<T>& water() const { return water_; }

 private:
  TaitWater<T> water_;
  T grain_density_;
  T g_;
  GeostaticLayer layer_;
  T k0_;
};

/// Puts the owned particles of a soil and a water set (lattices of the layer) into the state of
/// `profile`, at rest (zero velocities): soil effective stress; water pressure, apparent density
/// ρ_f = n ρ̃(p) from each water particle's porosity (1 where there is no soil) and mass. A
/// particle's height is up·x, `up` the upward unit vector (against gravity).
///
/// The particles stay where they are, so the water masses scale with the density (m = ρ_f V,
/// V = m/ρ_f as before): the volumes m/ρ_f then still tile the space. Raising the density
/// alone (masses of the uncompressed water) leaves volumes that shrink with depth by ρ̃₀/ρ̃(p)
/// (1 % at 10 m for c_f = 97.5 m/s) on a lattice that does not: the SPH pressure gradient then
/// returns ρ̃₀g instead of ρ̃(p)g, a net downward force on the water of ≈ p∇ρ̃/ρ̃ (100 N/m³ at
/// 10 m, 3 % of its weight) that drives a steady downward seepage and a growing pressure
/// drift. Calling it twice gives the same state. The soil's density and porosity are left as
/// they are: the grains are incompressible and the lattice is the configuration the stress
/// belongs to (the rate law is incremental).
template <int Dim, class SoilSet, class WaterSet, Scalar T>
void set_geostatic_state(SoilSet& soil, WaterSet& water, const GeostaticProfile<T>& profile,
                         const Vec<Dim, T>& up = Vec<Dim, T>::Unit(Dim - 1)) {
  Vec<3, T> up3 = Vec<3, T>::Zero();
  up3.template head<Dim>() = up;
  for (index_t i = 0; i < soil.owned_size(); ++i) {
    const T y = up.dot(soil.template get<field::Position>(i));
    soil.template get<field::EffectiveStress>(i) =
        profile.effective_stress(y, T(soil.template get<field::Porosity>(i)), up3);
    soil.template get<field::Velocity>(i).setZero();
  }
  for (index_t a = 0; a < water.owned_size(); ++a) {
    const T y = up.dot(water.template get<field::Position>(a));
    auto& rho = water.template get<field::Density>(a);
    const T volume = water.template get<field::Mass>(a) / rho;
    const T p = profile.pressure(y);
    rho = water.template get<field::Porosity>(a) * profile.water().density(p);
    water.template get<field::Mass>(a) = rho * volume;
    water.template get<field::Pressure>(a) = p;
    water.template get<field::Velocity>(a).setZero();
  }
}

/// Upward unit vector of mixture `m`: −g/|g|, or e_{Dim−1} without gravity.
template <class M>
Vec<M::dim, typename M::scalar_type> upward(const M& m) {
  using V = Vec<M::dim, typename M::scalar_type>;
  const typename M::scalar_type g = m.params.gravity.norm();
  return g > 0 ? V(-m.params.gravity / g) : V(V::Unit(M::dim - 1));
}

/// The geostatic profile of mixture `m`'s materials and gravity for a layer (heights along
/// upward(m)); K₀ = ν/(1 − ν) of the soil law unless the layer sets it.
template <class M>
GeostaticProfile<typename M::scalar_type> geostatic_profile(const M& m, const GeostaticLayer& layer) {
  using T = typename M::scalar_type;
  T k0 = T(layer.k0);
  if (std::isnan(layer.k0)) {
    if constexpr (requires { m.soil_law.poisson_ratio(); }) {
      const T nu = m.soil_law.poisson_ratio();
      k0 = nu / (T(1) - nu);
    } else {
      throw std::invalid_argument("geostatic_profile: the soil law has no Poisson's ratio; set GeostaticLayer::k0");
    }
  }
  const TaitWater<T> water = m.water_eos;  // the closed-form rest profile is Tait's
  return GeostaticProfile<T>(water, T(m.params.soil_grain_density), T(m.params.gravity.norm()), layer, k0);
}

/// Puts mixture `m` (its owned particles) into the geostatic rest state of `layer` under its
/// own materials and gravity (heights along upward(m)). Without gravity this is the
/// stress-free state at p = 0.
template <class M>
void set_geostatic_state(M& m, const GeostaticLayer& layer) {
  set_geostatic_state<M::dim>(m.soil, m.water, geostatic_profile(m, layer), upward(m));
}

}  // namespace sphmix
