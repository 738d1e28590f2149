#pragma once
/// \file
/// Alias templates naming the standard assemblies, so that a solver reads like the paper.

#include <sphmix/boundary/ghost_box.hpp>
#include <sphmix/boundary/plate.hpp>
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/step/stepping.hpp>

namespace sphmix {

/// The paper's section 3: every term of eq. 12–25, Darcy drag implicit by default.
template <class B, class Integrator = Midpoint>
using PaperMixtureStep =
    SteppingPolicyWith<Integrator, B, terms::MassAndPorosity, terms::DensityDiffusion, terms::EffectiveStressRate,
                       terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, terms::SoilArtificialStress,
                       terms::WaterPressureGradient, terms::WaterArtificialViscosity, terms::WaterArtificialPressure,
                       terms::WaterViscousStress, terms::PorePressureCoupling, terms::DarcyDrag, terms::Gravity>;

/// The paper's assembly with the skeleton's hourglass control (ζ = 0.05), for a saturated soil
/// that may reach its strength (a PlasticLaw such as DruckerPrager): at its limit a plastic
/// skeleton has nothing but this term to resist the zero-energy modes of SPH
/// (physics/terms/hourglass.hpp). PaperMixtureStep leaves it out: the elastic consolidation
/// cases are validated without it.
template <class B, class Integrator = Midpoint>
using PlasticMixtureStep =
    SteppingPolicyWith<Integrator, B, terms::MassAndPorosity, terms::DensityDiffusion, terms::EffectiveStressRate,
                       terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, terms::SoilArtificialStress,
                       terms::WaterPressureGradient, terms::WaterArtificialViscosity, terms::WaterArtificialPressure,
                       terms::WaterViscousStress, terms::PorePressureCoupling, terms::DarcyDrag, terms::Gravity,
                       terms::SoilHourglassControl>;

/// Dry soil alone (no water particles): the skeleton's mass and stress terms, its artificial
/// viscosity and stress, gravity, a damping for dynamic relaxation (off until its coefficient
/// is set: `step.term<terms::Damping>().soil = c`) and the hourglass control of the skeleton
/// (ζ = 0.05; 0 switches it off: `step.term<terms::SoilHourglassControl>().zeta`). The stable
/// step is the skeleton's own P wave's.
template <class B, class Integrator = VelocityVerlet>
using DrySoilStep =
    SteppingPolicyWith<Integrator, B, terms::MassAndPorosity, terms::EffectiveStressRate, terms::EffectiveStressDivergence,
                       terms::SoilArtificialViscosity, terms::SoilArtificialStress, terms::Gravity, terms::Damping,
                       terms::SoilHourglassControl>;

/// Water alone (no soil particles): the water's mass with δ-SPH, its pressure gradient,
/// artificial viscosity and pressure, viscous stress, gravity and `terms::Damping`. Where no
/// soil is within reach the water's porosity is 1, so the same terms are those of free water;
/// the stable step is the water's own sound speed's ("water wave (CFL)").
template <class B, class Integrator = VelocityVerlet>
using WaterOnlyStep =
    SteppingPolicyWith<Integrator, B, terms::MassAndPorosity, terms::DensityDiffusion, terms::WaterPressureGradient,
                       terms::WaterArtificialViscosity, terms::WaterArtificialPressure, terms::WaterViscousStress,
                       terms::Gravity, terms::Damping>;

/// The paper's section 4 boundaries: ghost walls and a (servo) contact plate.
template <int Dim, class T = double>
using WallsAndPlates = Boundaries<GhostBox<Dim, T>>;

/// The standard mixture type: Wendland C2, linear elastic soil, Tait water.
template <int Dim, class T = double>
using StandardMixture = Mixture<Dim, T, WendlandC2<Dim, T>, LinearElastic<T>, TaitWater<T>>;

}  // namespace sphmix
