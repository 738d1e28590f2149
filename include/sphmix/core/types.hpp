#pragma once
/// \file
/// Basic vocabulary shared by every sphmix header: the dimension-and-scalar parametrised
/// vector and matrix types, and the index type.
///
/// Units: sphmix is unit-agnostic but every shipped scenario and test uses SI (m, s, kg, Pa).

#include <Eigen/Core>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace sphmix {

/// Index of a particle inside one particle set.
using index_t = std::size_t;

/// Stable identity of a particle across reorders, removals and (later) ranks.
using global_id_t = std::uint64_t;

/// Fixed-size column vector of the spatial dimension.
template <int Dim, class T>
using Vec = Eigen::Matrix<T, Dim, 1>;

/// Fixed-size square matrix of the spatial dimension (stress, strain rate, correction matrix).
template <int Dim, class T>
using Mat = Eigen::Matrix<T, Dim, Dim>;

/// Spatial dimensions sphmix supports.
template <int Dim>
concept SupportedDimension = (Dim == 2 || Dim == 3);

/// Scalar types sphmix supports.
template <class T>
concept Scalar = std::floating_point<T>;

namespace detail {
template <class T>
constexpr T pi = T(3.141592653589793238462643383279502884L);

/// Zero of a scalar or of a fixed-size Eigen type.
template <class V>
V zero_value() {
  if constexpr (std::is_arithmetic_v<V>) {
    return V(0);
  } else {
    return V::Zero();
  }
}
}  // namespace detail

}  // namespace sphmix
