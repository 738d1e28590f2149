#pragma once
/// \file
/// Ghost-particle walls by mirroring (Libersky/Randles style): every particle within one
/// support radius of a plane wall gets a halo copy reflected through the wall, and a particle
/// near several walls (a corner) also gets the images reflected through each subset of them.
/// Ghosts carry
///  - position x_g = x − 2 d n (d = distance to the wall, n its unit normal into the body);
///  - velocity relative to the wall: free-slip reflects its normal component, no-slip reverses
///    it, so the wall is impermeable and moves with its own velocity;
///  - effective stress R σ′ R with R = I − 2 n nᵀ (no shear on a free-slip wall), and the
///    same density, porosity and mass;
///  - water pressure p + ρ̃₀ g·(x_g − x): the hydrostatic extrapolation, so that water at rest
///    under gravity stays at rest (Adami et al. 2012); without gravity this is p itself.
/// A wall may be *permeable* to water (a drained plate): its water ghosts then keep the
/// velocity of their source (water flows through, ∂v/∂n = 0) and take the pressure −p, so
/// that the pressure passes through zero on the wall (a drained, p = 0 boundary, linearly
/// extrapolated). Water sources that have crossed a permeable wall make no ghost.
/// The same planes serve 2-D and 3-D.

#include <sphmix/physics/mixture.hpp>

#include <stdexcept>
#include <vector>

namespace sphmix {

enum class Slip { free, none };

template <int Dim, Scalar T = double>
struct WallPlane {
  Vec<Dim, T> point;                               ///< a point on the wall [m]
  Vec<Dim, T> normal;                              ///< unit normal pointing into the material
  Vec<Dim, T> velocity = Vec<Dim, T>::Zero();      ///< wall velocity [m/s]
  bool permeable = false;                          ///< lets water through (drained)
};

template <int Dim, Scalar T = double>
class MirrorWalls {
 public:
  static constexpr const char* name = "ghost walls";

  MirrorWalls(std::vector<WallPlane<Dim, T>> planes, Slip slip) : planes_(std::move(planes)), slip_(slip) {
    if (planes_.size() > 16) throw std::invalid_argument("MirrorWalls: at most 16 planes");
    for (auto& p : planes_) p.normal.normalize();
  }

  [[nodiscard]] const std::vector<WallPlane<Dim, T>>& planes() const { return planes_; }
  [[nodiscard]] std::vector<WallPlane<Dim, T>>& planes() { return planes_; }
  [[nodiscard]] Slip slip() const { return slip_; }

  template <class M>
  void soil_halo(M& m) const {
    mirror(m, m.soil, m.soil_halo, false, [](auto& set, index_t src, index_t g, const Mat3<T>& r, int) {
      set.template get<field::EffectiveStress>(g) = r * set.template get<field::EffectiveStress>(src) * r;
    });
  }

  template <class M>
  void water_halo(M& m) const {
    const T rho0 = m.water_eos.reference_density();
    const Vec<Dim, T> g = m.params.gravity;
    mirror(m, m.water, m.water_halo, true, [&](auto& set, index_t src, index_t gh, const Mat3<T>&, int sign) {
      const Vec<Dim, T> dx = set.template get<field::Position>(gh) - set.template get<field::Position>(src);
      set.template get<field::Pressure>(gh) = T(sign) * (set.template get<field::Pressure>(src) + rho0 * g.dot(dx));
    });
  }

  /// Bit k set when plane k is permeable.
  [[nodiscard]] unsigned permeable_mask() const {
    unsigned mask = 0;
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      if (planes_[k].permeable) mask |= 1u << k;
    }
    return mask;
  }

 private:
  template <class M, class Set, class Halo, class Extra>
  void mirror(M& m, Set& set, Halo& halo, bool water, Extra&& extra) const {
    const T reach = m.kernel.support_radius();
    const index_t n = set.owned_size();
    const std::size_t np = planes_.size();
    for (index_t i = 0; i < n; ++i) {
      const Vec<Dim, T> x = set.template get<field::Position>(i);
      unsigned near = 0;
      bool outside = false;
      for (std::size_t k = 0; k < np; ++k) {
        const T d = (x - planes_[k].point).dot(planes_[k].normal);
        if (d < reach) near |= 1u << k;
        outside = outside || d <= T(0);
      }
      if (outside && water) continue;  // past a drained plate, on its way out
      // Every non-empty subset of the near walls: single mirrors and corner images.
      for (unsigned subset = near; subset != 0; subset = (subset - 1) & near) {
        Vec<Dim, T> xg = x;
        Vec<Dim, T> vg = set.template get<field::Velocity>(i);
        Mat<Dim, T> r = Mat<Dim, T>::Identity();
        int sign = 1;
        for (std::size_t k = 0; k < np; ++k) {
          if (!(subset & (1u << k))) continue;
          const WallPlane<Dim, T>& pl = planes_[k];
          const T d = (xg - pl.point).dot(pl.normal);
          xg -= T(2) * d * pl.normal;
          const Mat<Dim, T> rk = Mat<Dim, T>::Identity() - T(2) * pl.normal * pl.normal.transpose();
          r = rk * r;
          if (water && pl.permeable) {
            sign = -sign;  // drained: p passes through zero, water flows through unchanged
            continue;
          }
          Vec<Dim, T> rel = vg - pl.velocity;
          if (slip_ == Slip::free) {
            rel -= T(2) * rel.dot(pl.normal) * pl.normal;
          } else {
            rel = -rel;
          }
          vg = pl.velocity + rel;
        }
        const index_t g = set.add_halo_copy(i, xg);
        set.template get<field::Velocity>(g) = vg;
        extra(set, i, g, embed3<Dim, T>(r) + corner3<Dim, T>(), sign);
        halo.add(i, r, subset);
      }
    }
  }

  // The 3 × 3 reflection of a 2-D reflection keeps z (embed3 leaves a zero there).
  template <int D, class S>
  static Mat3<S> corner3() {
    Mat3<S> c = Mat3<S>::Zero();
    if constexpr (D == 2) c(2, 2) = S(1);
    return c;
  }

  std::vector<WallPlane<Dim, T>> planes_;
  Slip slip_;
};

}  // namespace sphmix
