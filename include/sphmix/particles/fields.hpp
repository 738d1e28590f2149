#pragma once
/// \file
/// Field tags for particle sets. A tag names one per-particle quantity and says its value type
/// for a given dimension and scalar; a ParticleSet is a structure of arrays over a pack of tags.
///
/// A tag is a plain struct with
///   - `template <int Dim, class T> using type = ...;` the per-particle value type,
///   - `static constexpr const char* label`: the name used in output files.
/// Users add their own tags the same way; nothing else needs to know about them.

#include <sphmix/core/types.hpp>

#include <concepts>
#include <type_traits>

namespace sphmix {

/// What a field tag must provide.
template <class Tag>
concept FieldTag = requires {
  typename Tag::template type<2, double>;
  typename Tag::template type<3, double>;
  { Tag::label } -> std::convertible_to<const char*>;
};

/// The value type of field `Tag` for dimension Dim and scalar T.
template <class Tag, int Dim, class T>
using field_value_t = typename Tag::template type<Dim, T>;

namespace field {

/// Helpers for defining tags.
template <class>
struct ScalarField {
  template <int Dim, class T>
  using type = T;
};
template <class>
struct VectorField {
  template <int Dim, class T>
  using type = Vec<Dim, T>;
};
template <class>
struct TensorField {
  template <int Dim, class T>
  using type = Mat<Dim, T>;
};

// clang-format off
/// Stable global identity; every ParticleSet carries it.
struct GlobalId  { template <int, class> using type = global_id_t; static constexpr const char* label = "global_id"; };
/// Position x [m].
struct Position  : VectorField<Position>  { static constexpr const char* label = "position"; };
/// Velocity v [m/s].
struct Velocity  : VectorField<Velocity>  { static constexpr const char* label = "velocity"; };
/// Acceleration dv/dt [m/s²].
struct Acceleration : VectorField<Acceleration> { static constexpr const char* label = "acceleration"; };
/// Particle mass m [kg] (per metre of thickness in 2-D).
struct Mass      : ScalarField<Mass>      { static constexpr const char* label = "mass"; };
/// Density ρ [kg/m³] (apparent density for a phase of a mixture).
struct Density   : ScalarField<Density>   { static constexpr const char* label = "density"; };
/// Rate of density dρ/dt [kg/m³/s].
struct DensityRate : ScalarField<DensityRate> { static constexpr const char* label = "density_rate"; };
// clang-format on

}  // namespace field
}  // namespace sphmix
