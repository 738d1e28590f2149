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
#include <stdexcept>
#include <string>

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
  // Per axis, every whole number of periods k ≠ 0 that brings a particle within one support
  // radius of the box (x + kL in (lo − reach, hi + reach)): ±1 on a box wider than two
  // supports, more on a narrower one (with one image an axis, a particle that is within reach
  // of both faces of a narrow box saw only one side's images, and its kernel sums came out
  // short). Images are made for every choice of one offset on each axis of every non-empty
  // subset of the axes, subset by subset, so that for wide boxes the order is the ±1 images'.
  static constexpr int kMaxOffsets = 8;  // a period of at least a quarter of the support radius
  template <class Set, class Halo>
  void images(T reach, Set& set, Halo& halo) const {
    std::array<int, Dim> periods{};
    for (int d = 0; d < Dim; ++d) {
      if (!periodic_[d]) continue;
      const T len = hi_[d] - lo_[d];
      if (!(len > T(0) && reach / len < T(kMaxOffsets / 2)))
        throw std::invalid_argument("PeriodicBox: the period along axis " + std::to_string(d) + " (" +
                                    std::to_string(double(len)) + " m) is below a quarter of the support radius (" +
                                    std::to_string(double(reach)) + " m)");
      periods[d] = 1 + int(std::floor(reach / len));
    }
    const index_t n = set.owned_size();
    for (index_t i = 0; i < n; ++i) {
      const Vec<Dim, T> x = set.template get<field::Position>(i);
      std::array<std::array<int, kMaxOffsets>, Dim> offsets{};
      std::array<int, Dim> count{};
      for (int d = 0; d < Dim; ++d) {
        if (!periodic_[d]) continue;
        const T len = hi_[d] - lo_[d];
        for (int k = 1; k <= periods[d]; ++k) {
          if (x[d] - lo_[d] < reach - T(k - 1) * len) offsets[d][count[d]++] = +k;
          if (hi_[d] - x[d] < reach - T(k - 1) * len) offsets[d][count[d]++] = -k;
        }
      }
      for (unsigned subset = 1; subset < (1u << Dim); ++subset) {
        bool valid = true;
        for (int d = 0; d < Dim; ++d) valid = valid && (!(subset & (1u << d)) || count[d] > 0);
        if (!valid) continue;
        // An odometer over the chosen axes' offsets.
        std::array<int, Dim> pick{};
        while (true) {
          Vec<Dim, T> shift = Vec<Dim, T>::Zero();
          for (int d = 0; d < Dim; ++d)
            if (subset & (1u << d)) shift[d] = T(offsets[d][pick[d]]) * (hi_[d] - lo_[d]);
          set.add_halo_copy(i, x + shift);
          halo.add(i, Mat<Dim, T>::Identity(), 0u);
          int d = 0;
          for (; d < Dim; ++d) {
            if (!(subset & (1u << d))) continue;
            if (++pick[d] < count[d]) break;
            pick[d] = 0;
          }
          if (d == Dim) break;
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
