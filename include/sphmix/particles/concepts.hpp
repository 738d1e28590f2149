#pragma once
/// \file
/// Concepts for particle containers.

#include <sphmix/particles/fields.hpp>

#include <concepts>
#include <vector>

namespace sphmix {

/// A container of one phase's particles: a structure of arrays with typed fields, positions
/// among them, owned particles first and halo copies after.
template <class P>
concept ParticleContainer =
    requires { typename P::scalar_type; } && SupportedDimension<P::dim> && requires(P& p, const P& cp) {
      { cp.size() } -> std::convertible_to<index_t>;
      { cp.owned_size() } -> std::convertible_to<index_t>;
      { cp.template get<field::Position>() } -> std::same_as<const std::vector<Vec<P::dim, typename P::scalar_type>>&>;
      { cp.template get<field::GlobalId>() } -> std::same_as<const std::vector<global_id_t>&>;
      p.permute(std::vector<index_t>{});
    };

/// A particle container that stores every one of the given fields.
template <class P, class... Tags>
concept ParticleSetWith = ParticleContainer<P> && (P::template has<Tags> && ...);

/// Step-by-step check with one readable sentence per missing requirement.
template <class P>
consteval bool check_particle_container() {
  static_assert(
      requires { typename P::scalar_type; }, "ParticleContainer: the type must define 'scalar_type'");
  static_assert(
      requires { P::dim; }, "ParticleContainer: the type must define 'static constexpr int dim'");
  static_assert(
      requires(const P& p) {
        { p.size() } -> std::convertible_to<index_t>;
      }, "ParticleContainer: the type must define 'size()'");
  static_assert(
      requires(const P& p) {
        { p.owned_size() } -> std::convertible_to<index_t>;
      }, "ParticleContainer: the type must define 'owned_size()' (owned particles come before halo copies)");
  static_assert(
      requires(const P& p) { p.template get<field::Position>(); },
      "ParticleContainer: the type must store field::Position and expose it as get<field::Position>()");
  static_assert(
      requires(const P& p) { p.template get<field::GlobalId>(); },
      "ParticleContainer: the type must store field::GlobalId (a stable id per particle)");
  return true;
}

}  // namespace sphmix
