#pragma once
/// \file
/// The NeighbourSearch concept: a structure built over one particle set's positions that visits,
/// for any query point, every particle of that set within a fixed radius.
///
/// Visits are callbacks, f(j, x_ij, r), with j the index in the searched set, x_ij = x_query − x_j
/// and r = |x_ij| < radius(); no list is built. A query at a particle of the searched set itself
/// visits that particle too (r = 0): SPH sums that need the self term (density, Shepard) get it,
/// and gradients are unaffected since ∇W(0) = 0.

#include <sphmix/core/types.hpp>

#include <concepts>

namespace sphmix {

namespace detail {
/// A stand-in callback used only to state the concept.
template <int Dim, class T>
struct NeighbourVisitorArchetype {
  void operator()(index_t, const Vec<Dim, T>&, T) const {}
};
}  // namespace detail

template <class S>
concept NeighbourSearch = requires {
  typename S::scalar_type;
} && SupportedDimension<S::dim> && requires(const S& s, const Vec<S::dim, typename S::scalar_type>& x) {
  { s.radius() } -> std::convertible_to<typename S::scalar_type>;
  { s.size() } -> std::convertible_to<index_t>;
  s.for_each_neighbour(x, detail::NeighbourVisitorArchetype<S::dim, typename S::scalar_type>{});
};

template <class S>
consteval bool check_neighbour_search() {
  static_assert(
      requires { typename S::scalar_type; }, "NeighbourSearch: the type must define 'scalar_type'");
  static_assert(
      requires { S::dim; }, "NeighbourSearch: the type must define 'static constexpr int dim'");
  if constexpr (requires {
                  typename S::scalar_type;
                  S::dim;
                }) {
    using T = typename S::scalar_type;
    static_assert(
        requires(const S& s) {
          { s.radius() } -> std::convertible_to<T>;
        }, "NeighbourSearch: the type must define 'radius()', the search radius");
    static_assert(
        requires(const S& s) {
          { s.size() } -> std::convertible_to<index_t>;
        }, "NeighbourSearch: the type must define 'size()', the number of particles searched");
    static_assert(
        requires(const S& s, const Vec<S::dim, T>& x) {
          s.for_each_neighbour(x, detail::NeighbourVisitorArchetype<S::dim, T>{});
        },
        "NeighbourSearch: the type must define 'for_each_neighbour(x, f)' calling f(j, x_ij, r) for every particle "
        "within radius()");
  }
  return true;
}

}  // namespace sphmix
