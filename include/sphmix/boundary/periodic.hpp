#pragma once
/// \file
/// Periodic boundaries along any of the axes of a box: particles within one support radius of
/// a face get halo images shifted by the period (and, near edges and corners, by every
/// combination of periods), and owned particles that leave the box re-enter on the other side.
/// Physics code sees the images as ordinary neighbours: no special case anywhere.
/// Beside ghost walls (MirrorWalls, PhaseWalls, the box handlers) list the periodic box first,
/// `Boundaries<PeriodicBox<D>, MirrorWalls<D>>`: the walls then mirror its images as well, and
/// the corner where a periodic seam meets a wall is complete (tests/boundary/test_periodic_walls.cpp).

#include <sphmix/boundary/concepts.hpp>
#include <sphmix/physics/mixture.hpp>

#include <array>
#include <cmath>

namespace sphmix {

template <int Dim, Scalar T = double>
class PeriodicBox {
 public:
  static constexpr const char* name = "periodic box";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::soil_halo | BoundaryHooks::water_halo | BoundaryHooks::after_step;

  /// Periodic along every axis with periodic[d] true, over [lo[d], hi[d]).
  PeriodicBox(Vec<Dim, T> lo, Vec<Dim, T> hi, std::array<bool, Dim> periodic) : lo_(lo), hi_(hi), periodic_(periodic) {}

  template <class M>
  void soil_halo(M& m) const {
    images(m.kernel.support_radius(), m.soil, m.soil_halo);
  }
  template <class M>
  void water_halo(M& m) const {
    images(m.kernel.support_radius(), m.water, m.water_halo);
  }
  template <class M>
  void after_step(M& m, T) const {
    wrap(m.soil);
    wrap(m.water);
  }

 private:
  template <class Set, class Halo>
  void images(T reach, Set& set, Halo& halo) const {
    const index_t n = set.owned_size();
    for (index_t i = 0; i < n; ++i) {
      const Vec<Dim, T> x = set.template get<field::Position>(i);
      // Per axis: shift of −L, 0 or +L needed for an image to reach the other side.
      std::array<int, Dim> options{};
      for (int d = 0; d < Dim; ++d) {
        options[d] = 0;
        if (!periodic_[d]) continue;
        if (x[d] - lo_[d] < reach)
          options[d] = +1;
        else if (hi_[d] - x[d] < reach)
          options[d] = -1;
      }
      for (unsigned subset = 1; subset < (1u << Dim); ++subset) {
        bool valid = true;
        Vec<Dim, T> shift = Vec<Dim, T>::Zero();
        for (int d = 0; d < Dim; ++d) {
          if (!(subset & (1u << d))) continue;
          if (options[d] == 0) {
            valid = false;
            break;
          }
          shift[d] = T(options[d]) * (hi_[d] - lo_[d]);
        }
        if (valid) {
          set.add_halo_copy(i, x + shift);
          halo.add(i, Mat<Dim, T>::Identity(), 0u);
        }
      }
    }
  }

  template <class Set>
  void wrap(Set& set) const {
    auto& x = set.template get<field::Position>();
    for (index_t i = 0; i < set.owned_size(); ++i) {
      for (int d = 0; d < Dim; ++d) {
        if (!periodic_[d]) continue;
        const T len = hi_[d] - lo_[d];
        x[i][d] = lo_[d] + (x[i][d] - lo_[d]) - len * std::floor((x[i][d] - lo_[d]) / len);
      }
    }
  }

  Vec<Dim, T> lo_, hi_;
  std::array<bool, Dim> periodic_;
};

}  // namespace sphmix
