#pragma once
/// \file
/// Field tags of the two-phase mixture and the particle sets of its phases.
///
/// Sign convention (used by every sphmix physics header): stresses are positive in tension
/// (continuum mechanics), pore pressure p is positive in compression, so the total stress is
/// σ = σ′ − p I (eq. 10 without the small viscous part). Units SI: m, s, kg, Pa.

#include <sphmix/particles/particle_set.hpp>

namespace sphmix {

/// 3 × 3 matrix, used for stresses in 2-D as well so that σ′_zz is tracked in plane strain.
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

namespace field {
// clang-format off
/// Porosity n ∈ (0, 1): evolved at soil particles (eq. 13), interpolated at water particles.
struct Porosity : ScalarField<Porosity> { static constexpr const char* label = "porosity"; };
/// Effective stress σ′ [Pa], tension positive, always 3 × 3 (plane strain keeps σ′_zz).
struct EffectiveStress { template <int, class T> using type = Mat3<T>; static constexpr const char* label = "effective_stress"; };
/// Pore water pressure p [Pa], compression positive (computed from the intrinsic density).
struct Pressure : ScalarField<Pressure> { static constexpr const char* label = "pressure"; };
// clang-format on
}  // namespace field

/// Soil skeleton particles. Density is the apparent density ρ_s = (1 − n) ρ̃_s; mass is
/// apparent too, m = (1 − n₀) ρ̃_s ΔV.
template <int Dim, Scalar T = double>
using SoilSet = ParticleSet<Dim, T, field::Position, field::Velocity, field::Mass, field::Density, field::Porosity,
                            field::EffectiveStress>;

/// Pore (or free) water particles. Density is the apparent density ρ_f = n ρ̃_f; mass
/// m = n₀ ρ̃_f ΔV. Porosity is interpolated from the soil around (1 in pure water).
template <int Dim, Scalar T = double>
using WaterSet = ParticleSet<Dim, T, field::Position, field::Velocity, field::Mass, field::Density, field::Porosity,
                             field::Pressure>;

}  // namespace sphmix
