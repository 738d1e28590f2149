#pragma once
/// \file
/// Shared pieces of the verification cases (docs/validation.md, "Verification suite"): the
/// materials and numerics are those of a ConsolidationScenario (so any consolidation TOML file
/// can supply them), the particles are saturated lattice boxes in 2-D or 3-D, and the stepping
/// policy is the paper's assembly (every term of section 3) plus, where a case needs one, an
/// extra term such as a surface traction.
///
/// Conventions as elsewhere in sphmix: y (2-D) or z (3-D) is up, gravity points down, stresses
/// are tension positive in σ′ (compression negative) while a load or a plate stress is
/// compression positive, and p is the pore pressure (compression positive).

#include <sphmix/scenario/consolidation.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/setup/lattice.hpp>
#include <sphmix/setup/geostatic.hpp>
#include <sphmix/step/assemblies.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace sphmix {

/// The paper's terms (section 3) followed by any extra terms, with a chosen integrator.
template <class B, class Integrator, class... Extra>
using PaperStepPlus =
    SteppingPolicyWith<Integrator, B, terms::MassAndPorosity, terms::DensityDiffusion, terms::EffectiveStressRate,
                       terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, terms::SoilArtificialStress,
                       terms::WaterPressureGradient, terms::WaterArtificialViscosity, terms::WaterArtificialPressure,
                       terms::WaterViscousStress, terms::PorePressureCoupling, terms::DarcyDrag, terms::Gravity,
                       Extra...>;

/// The paper's assembly with the numerics of scenario `s` (δ-SPH, drag integration, CFL).
template <class Integrator, class B, class... Extra>
PaperStepPlus<B, Integrator, Extra...> make_paper_step(B boundaries, const ConsolidationScenario& s, Extra... extra) {
  terms::DensityDiffusion diffusion;
  diffusion.delta = s.numerics.density_diffusion;
  diffusion.form = s.numerics.diffusion_form;
  PaperStepPlus<B, Integrator, Extra...> step(
      std::move(boundaries), terms::MassAndPorosity{}, diffusion, terms::EffectiveStressRate{},
      terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, terms::SoilArtificialStress{},
      terms::WaterPressureGradient{}, terms::WaterArtificialViscosity{}, terms::WaterArtificialPressure{},
      terms::WaterViscousStress{}, terms::PorePressureCoupling{}, terms::DarcyDrag(s.numerics.drag), terms::Gravity{},
      std::move(extra)...);
  step.cfl = s.numerics.cfl;
  return step;
}

/// Material constants of a scenario that the reference solutions need.
struct MixtureConstants {
  double n, rho_s, rho_f, rho_mix;  ///< porosity, apparent soil/water densities, ρ_s + ρ_f
  double M, K_f, G, nu;             ///< constrained modulus, water bulk modulus, shear modulus, Poisson
  double gamma_w, gamma_buoyant;    ///< ρ̃_f g, γ′ = (1 − n)(ρ̃_s − ρ̃_f) g [N/m³]
  double c_u;                       ///< undrained coupled wave speed √((M + K_f/n)/ρ_mix) [m/s]
  /// Critical hydraulic gradient for heave i_c = (1 − n)(ρ̃_s − ρ̃_f)/ρ̃_f = γ′/γ_w.
  [[nodiscard]] double critical_gradient() const { return gamma_buoyant / gamma_w; }
  /// Coefficient of earth pressure at rest K₀ = ν/(1 − ν).
  [[nodiscard]] double k0() const { return nu / (1 - nu); }
};

/// `g` is the gravity used for γ_w and γ′ (the drag law's g when the scenario has none).
inline MixtureConstants mixture_constants(const ConsolidationScenario& s, double g = 9.81) {
  MixtureConstants c{};
  c.n = s.soil.porosity;
  c.rho_s = (1 - c.n) * s.soil.grain_density;
  c.rho_f = c.n * s.water.density;
  c.rho_mix = c.rho_s + c.rho_f;
  c.M = s.constrained_modulus();
  c.K_f = s.water_bulk_modulus();
  c.G = s.soil.shear_modulus;
  c.nu = s.poisson_ratio();
  c.gamma_w = s.water.density * g;
  c.gamma_buoyant = (1 - c.n) * (s.soil.grain_density - s.water.density) * g;
  c.c_u = std::sqrt((c.M + c.K_f / c.n) / c.rho_mix);
  return c;
}

/// Sets the hydrostatic and geostatic rest state of a saturated layer whose top (soil surface
/// and water table) is at height `top`, with σ′_h = k0 σ′_v: set_geostatic_state(m, layer) of
/// setup/geostatic.hpp, which has the formulas and the reasons.
template <class M>
void set_geostatic_state(M& m, double top, double k0) {
  GeostaticLayer layer;
  layer.surface = top;
  layer.water_table = top;
  layer.k0 = k0;
  set_geostatic_state(m, layer);
}

/// Hydrostatic pressure of Tait water at depth z below the water table under the mixture's
/// gravity: the rest profile set_geostatic_state uses (0 above the table).
template <class M>
double hydrostatic_pressure(const M& m, double z) {
  return tait_hydrostatic_pressure(TaitWater<double>(m.water_eos), double(m.params.gravity.norm()), z);
}

namespace terms {

/// A uniform normal traction on a free soil surface: the soil particles listed (the surface
/// row, chosen once) share the force σ(t) A along −n (σ compression positive, n the outward
/// normal of the surface, A its area: m per metre in 2-D, m² in 3-D). At a drained surface the
/// total stress is the effective stress, so a load on the skeleton alone is the whole load.
/// The indices refer to owned soil particles; they follow the stepping policy's reorders
/// (on_reorder).
template <int Dim>
struct SurfaceTraction {
  static constexpr const char* name = "surface traction";
  static constexpr TermHooks hooks = TermHooks::on_reorder;
  std::vector<index_t> particles;
  Vec<Dim, double> outward = Vec<Dim, double>::UnitY();
  double area = 1;
  std::function<double(double)> stress = [](double) { return 0.0; };

  template <class M>
  void on_reorder(const M&, const std::vector<index_t>& soil_new_index, const std::vector<index_t>&) {
    for (index_t& i : particles) i = soil_new_index.at(i);
  }

  template <class M>
  void accumulate(M& m) const {
    if (particles.empty()) return;
    const double force = stress(double(m.time)) * area / double(particles.size());
    for (index_t i : particles) {
      m.soil_acc[i] -= (force / m.soil.template get<field::Mass>(i)) * outward;
    }
  }
};

}  // namespace terms

/// Indices of the owned soil particles within half a spacing of the highest one along e_Dim:
/// the top row of a lattice.
template <class M>
std::vector<index_t> top_soil_row(const M& m) {
  constexpr int D = M::dim;
  double top = -std::numeric_limits<double>::infinity();
  const auto& x = m.soil.template get<field::Position>();
  for (index_t i = 0; i < m.soil.owned_size(); ++i) top = std::max(top, double(x[i][D - 1]));
  std::vector<index_t> out;
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    if (x[i][D - 1] > top - 0.5 * m.params.spacing) out.push_back(i);
  return out;
}

/// Indices of owned particles of `set` whose coordinate e_Dim lies in [lo, hi).
template <int D, class Set>
std::vector<index_t> particles_in_layer(const Set& set, double lo, double hi) {
  std::vector<index_t> out;
  const auto& x = set.template get<field::Position>();
  for (index_t i = 0; i < set.owned_size(); ++i)
    if (x[i][D - 1] >= lo && x[i][D - 1] < hi) out.push_back(i);
  return out;
}

/// Mean of a scalar field over the listed particles.
template <class Tag, class Set>
double mean_of(const Set& set, const std::vector<index_t>& idx) {
  double s = 0;
  for (index_t i : idx) s += set.template get<Tag>(i);
  return idx.empty() ? 0.0 : s / double(idx.size());
}

/// Mean coordinate e_d of the listed particles.
template <class Set>
double mean_coordinate(const Set& set, const std::vector<index_t>& idx, int d) {
  double s = 0;
  for (index_t i : idx) s += set.template get<field::Position>(i)[d];
  return idx.empty() ? 0.0 : s / double(idx.size());
}

}  // namespace sphmix
