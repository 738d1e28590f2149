#pragma once
/// \file
/// Builds the paper's 2-D consolidation problem from a ConsolidationScenario: the particles,
/// the boundaries (free-slip or no-slip ghost walls left, right and bottom; a servo-controlled
/// porous plate on top) and the stepping policy. Used by examples/consolidation and by tests;
/// other codes can start from it for their own oedometer-like set-ups.

#include <sphmix/analysis/resources.hpp>
#include <sphmix/scenario/consolidation.hpp>
#include <sphmix/setup/geostatic.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/setup/servo.hpp>
#include <sphmix/step/assemblies.hpp>

#include <cmath>
#include <sstream>
#include <string>

namespace sphmix {

using ConsolidationMixture = StandardMixture<2>;
using ConsolidationBoundaries = WallsAndPlates<2>;
/// The paper's assembly (section 3 terms, section 4 boundaries); the integrator is the
/// scenario's numerics.integrator.
using ConsolidationStep = PaperMixtureStep<ConsolidationBoundaries, ChosenIntegrator>;

/// A saturated lattice box [lo, hi] of the scenario's soil and water (spacing
/// s.geometry.spacing), at rest and stress-free; gravity s.numerics.gravity along −e_Dim.
template <int Dim>
StandardMixture<Dim> make_saturated_box(const ConsolidationScenario& s, const Vec<Dim, double>& lo,
                                        const Vec<Dim, double>& hi) {
  return make_saturated_box<Dim>(s.soil, s.water, BoxLattice<Dim>{lo, hi, s.geometry.spacing, s.geometry.smoothing_ratio},
                                 s.numerics.gravity);
}

/// Particles and materials: a saturated layer of superimposed soil and water, at rest, without
/// gravity unless the scenario asks for it. Without gravity the layer is stress-free at p = 0;
/// with gravity it is in its geostatic rest state (setup/geostatic.hpp: hydrostatic Tait pore
/// pressure below the water table at the layer's top, σ′_v carrying the buoyant weight,
/// σ′_h = K₀σ′_v), so that only the load makes it consolidate: started stress-free it would
/// settle under its own weight (γ′H²/(2M), 2.2 times the 15 kPa load's σH/M for the paper's layer).
inline ConsolidationMixture make_consolidation_mixture(const ConsolidationScenario& s) {
  ConsolidationMixture m =
      make_saturated_box<2>(s, Vec<2, double>::Zero(), Vec<2, double>(s.geometry.width, s.geometry.height));
  if (s.numerics.gravity > 0) {
    GeostaticLayer layer;
    layer.surface = s.geometry.height;
    layer.water_table = s.geometry.height;
    set_geostatic_state(m, layer);
  }
  return m;
}

/// The sizes of the run make_consolidation_mixture and make_consolidation_step set up, from
/// the geometry and spacing alone (nothing is built, so it serves to refuse a run too large
/// for the machine): the lattice's particles per phase, the ghosts of its four mirrored faces
/// (three walls and the plate, within the kernel support, in spacings) and the lattice neighbours within
/// the pair lists' search radius (support plus the mixture's default skin).
inline RunSize consolidation_run_size(const ConsolidationScenario& s) {
  const double dd = s.geometry.spacing;
  const std::array<double, 2> cells{std::round(s.geometry.width / dd), std::round(s.geometry.height / dd)};
  const double support = double(ConsolidationMixture::kernel_type(s.smoothing_length()).support_radius()) / dd;
  const double search = support * (1.0 + ConsolidationMixture::default_skin_fraction);
  RunSize r;
  r.soil = cells[0] * cells[1];
  r.water = r.soil;
  r.soil_halo = mirrored_box_halo<2>(cells, support);
  r.water_halo = r.soil_halo;
  r.neighbours = lattice_neighbours<2>(search);
  r.search_radius_over_spacing = search;
  r.velocity_verlet = s.numerics.integrator == IntegratorKind::velocity_verlet;
  return r;
}

/// Undrained (coupled) wave speed c_u = √((M + K_f/n)/(ρ_s + ρ_f)) of the initial state.
inline double undrained_wave_speed(const ConsolidationScenario& s) { return undrained_wave_speed(s.soil, s.water); }

/// The automatic servo of the top plate (setup/servo.hpp) for the scenario's layer.
inline ServoDesign servo_design(const ConsolidationScenario& s) {
  return servo_design(s.soil, s.water, s.geometry.height);
}

/// Eq. 29's gain matched to the servo's impedance at the step `dt` (setup/servo.hpp).
inline double matched_servo_gain(const ConsolidationScenario& s, double dt) {
  return matched_servo_gain(s.soil, s.water, s.geometry.height, s.geometry.spacing, dt);
}

/// What the soil ghosts at the drained plate continue in a run of `s` with the step `dt`, and
/// why (for the run's header).
struct DrainedGhostsPick {
  DrainedGhosts ghosts = DrainedGhosts::effective_stress;
  std::string why;
};

/// numerics.drained_ghosts resolved. "auto": the total stress where the conductivity is below
/// the implicit drag's leak conductivity k_leak = f n g Δt (DarcyDrag::leak_conductivity:
/// 5.5e-4 m/s at the paper's step), the effective stress otherwise. Below k_leak the drag is
/// stiff at the plate, and with the effective stress the skeleton below the plate alternates
/// row by row and the pore pressure near it comes out low by 16-39 % of the load at
/// k <= 1e-4 m/s (docs/validation.md, "Low permeability"); with the total stress by 11-13 %, and
/// converging (3.8 % at k = 1e-6 m/s, Δd = H/40). Above it the total stress does not pay: at
/// k = 1e-3 m/s it gives 4.2 % against 5.0 % but an outflow 1.057 × Biot's against 1.026, and
/// for stiff water at k = 2e-3 m/s it makes the plate overshoot (12.7 % against 2.9 %). With the explicit drag the step is
/// already below what the drag allows, so k_leak < k and "auto" keeps the effective stress.
inline DrainedGhostsPick pick_drained_ghosts(const ConsolidationScenario& s, double dt) {
  switch (s.numerics.drained_ghosts) {
    case DrainedGhostsSetting::effective_stress:
      return {DrainedGhosts::effective_stress, "numerics.drained_ghosts = \"effective\""};
    case DrainedGhostsSetting::total_stress:
      return {DrainedGhosts::total_stress, "numerics.drained_ghosts = \"total\""};
    case DrainedGhostsSetting::automatic:
      break;
  }
  const double leak = terms::DarcyDrag::leak_conductivity(s.soil.porosity, s.water.density, s.soil.grain_density,
                                                          9.81, dt);
  const bool total = s.numerics.drag == terms::DragIntegration::implicit && s.soil.conductivity < leak;
  std::ostringstream why;
  why.precision(3);
  if (s.numerics.drag != terms::DragIntegration::implicit) {
    why << "auto: the drag is explicit";
  } else {
    why << "auto: soil.conductivity = " << s.soil.conductivity << " m/s is " << (total ? "below" : "not below")
        << " the implicit drag's leak conductivity " << leak << " m/s";
  }
  return {total ? DrainedGhosts::total_stress : DrainedGhosts::effective_stress, why.str()};
}

/// Walls, the servo plate and every term of the paper, configured from the scenario. `dt` is
/// the time step the run will use (for the automatic servo gain and drained_ghosts = "auto").
inline ConsolidationStep make_consolidation_step(const ConsolidationScenario& s, double dt) {
  const double w = s.geometry.width;
  const double h = s.geometry.height;
  std::vector<WallPlane<2>> walls{{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                  {Vec<2, double>(w, 0), Vec<2, double>(-1, 0)},
                                  {Vec<2, double>(0, 0), Vec<2, double>(0, 1)}};
  Plate<2>::Options top;
  top.point = Vec<2, double>(0, h + s.load.plate_gap);
  top.normal = Vec<2, double>(0, -1);
  top.area = w;
  top.contact_distance = 0.5 * s.geometry.spacing;
  top.penetration_factor = s.load.penetration_factor;
  top.friction = s.load.friction;
  top.porous = true;
  top.servo = true;
  if (s.load.servo_gain > 0) {
    top.servo_gain = s.load.servo_gain;  // eq. 29 as in the paper
  } else {
    set_matched_servo<2>(top, s.soil, s.water, s.geometry.height, s.geometry.spacing, dt);
  }
  const double stress = s.load.stress;
  const double ramp = s.load.ramp_time;
  top.target = [stress, ramp](double t) { return ramp > 0 ? stress * std::min(1.0, t / ramp) : stress; };
  ConsolidationBoundaries b(GhostBox<2>(walls, {Plate<2>(top)}, s.walls.slip));
  terms::DensityDiffusion diffusion;
  diffusion.delta = s.numerics.density_diffusion;
  diffusion.form = s.numerics.diffusion_form;
  ConsolidationStep step(
      std::move(b), terms::MassAndPorosity{}, diffusion, terms::EffectiveStressRate{},
      terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, terms::SoilArtificialStress{},
      terms::WaterPressureGradient{}, terms::WaterArtificialViscosity{}, terms::WaterArtificialPressure{},
      terms::WaterViscousStress{}, terms::PorePressureCoupling{}, terms::DarcyDrag(s.numerics.drag), terms::Gravity{});
  step.cfl = s.numerics.cfl;
  step.integrator = s.numerics.integrator;
  step.drained_ghosts = pick_drained_ghosts(s, dt).ghosts;
  return step;
}

/// The time step a run of `s` uses, and the limit that binds: the stepping policy's stability
/// limit at the initial state `m` (the coupled-wave CFL limit, or a stricter one of a term), or
/// the fixed numerics.time_step, which must not exceed that limit. Throws ScenarioError naming
/// the key, the value and the allowed range (with the limit and what sets it) otherwise.
inline TimeStepChoice consolidation_time_step(const ConsolidationScenario& s, const ConsolidationMixture& m) {
  const ConsolidationStep probe = make_consolidation_step(s, 1.0);  // the gain does not enter the limit
  TimeStepChoice limit = probe.time_step(m);
  const double requested = s.numerics.time_step;
  if (requested > 0) {
    if (!(requested <= limit.dt)) {
      using detail::scenario::format_number;
      std::ostringstream msg;
      msg << "numerics.time_step = " << format_number(requested) << " is outside the allowed range [0, "
          << format_number(limit.dt) << "] (0 = adaptive; the upper end is the stability limit set by the "
          << limit.binding << " with numerics.cfl = " << format_number(s.numerics.cfl) << ")";
      throw ScenarioError(msg.str(), "numerics.time_step");
    }
    limit.dt = requested;  // `binding` still names the limit it was checked against
  }
  return limit;
}

/// The top plate of a consolidation step.
inline Plate<2>& consolidation_plate(ConsolidationStep& step) {
  return std::get<0>(step.boundaries().handlers).plates()[0];
}

}  // namespace sphmix
