#pragma once
/// \file
/// Ghost-particle walls by mirroring (Libersky/Randles style): every particle within one
/// support radius of a plane wall gets a halo copy reflected through the wall, and a particle
/// near several walls (a corner) also gets the images reflected through each subset of them.
/// Ghosts carry
///  - position x_g = x − 2 d n (d = distance to the wall, n its unit normal into the body);
///  - velocity relative to the wall: free-slip reflects its normal component, no-slip reverses
///    it, so the wall is impermeable and moves with its own velocity;
///  - effective stress R σ′ Rᵀ − ρ′ (g·(x_g − x)) ĝĝᵀ, R the product of I − 2 n nᵀ over the
///    free-slip walls the image is made through: a free-slip wall changes the sign of the
///    shear σ′·n − (n·σ′·n) n and so carries none; a no-slip wall continues the stress
///    unchanged and so carries the shear of the soil beside it, which its reversed ghost
///    velocities build up (reflected there, that shear was reacted by nothing: the columns
///    beside the wall slid down it, and the consolidation case blew up after 4–5 s). Plus the
///    geostatic extrapolation of the vertical effective stress, so that soil at rest under
///    gravity stays at rest. At rest ∇·σ′ = −ρ′ g with ρ′ the buoyant apparent density
///    ρ_s − (1 − n) ρ̃₀ when the body has water (the rest of the weight is carried by the pore
///    pressure) and ρ_s when it is dry; without gravity this is R σ′ Rᵀ itself. Density, porosity and mass are the source's;
///  - water pressure p + ρ̃ g·(x_g − x) with the water's intrinsic density ρ̃ over the way
///    (hydrostatic_extrapolation): the hydrostatic extrapolation, so that water at rest under
///    gravity stays at rest (Adami et al. 2012); without gravity this is p itself.
/// A wall may be *permeable* to water (a drained plate): its water ghosts then keep the
/// velocity of their source (water flows through, ∂v/∂n = 0) and take the pressure −p, so
/// that the pressure passes through zero on the wall (a drained, p = 0 boundary, linearly
/// extrapolated; for hydrostatic water below the wall, −p is also its hydrostatic
/// extrapolation). At a corner the hydrostatic shift applies to the reflections through
/// impermeable walls only, and each permeable reflection then changes the sign.
/// Water sources that have crossed a permeable wall make no ghost.
/// Halo particles already there that no wall made (a PeriodicBox's images, when the box is
/// listed before the walls) are mirrored too, so that along a periodic axis beside a wall the
/// seam has its corner images and looks like anywhere else along the axis.
/// A plane may be free-slip whatever the walls' slip (`free_slip`): a contact plate's ghosts
/// are, since the plate's tangential traction is its contact's friction (Plate::ghost_plane).
/// A corner image is made through its planes from the last to the first. For fixed walls the
/// order does not matter; where a plane moves along a no-slip one, the two orders differ by
/// twice its normal velocity. The box handlers list their plates after their walls, so a
/// corner image is the walls' image of the plate's image: the walls go on past the plate (it
/// slides inside the box), and meet the plate's images above it as they meet the soil below.
/// (The other order made the corner images beside a servo plate sinking at v_p move at 3 v_p,
/// against −v_p for the wall's own images of the same particles; docs/model.md.)
/// The same planes serve 2-D and 3-D.

#include <sphmix/boundary/concepts.hpp>
#include <sphmix/physics/mixture.hpp>

#include <bit>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

enum class Slip { free, none };

template <int Dim, Scalar T = double>
struct WallPlane {
  Vec<Dim, T> point;                           ///< a point on the wall [m]
  Vec<Dim, T> normal;                          ///< unit normal pointing into the material
  Vec<Dim, T> velocity = Vec<Dim, T>::Zero();  ///< wall velocity [m/s]
  bool permeable = false;                      ///< lets water through (drained)
  bool free_slip = false;                      ///< free-slip even when the walls are no-slip
};

template <int Dim, Scalar T = double>
class MirrorWalls {
 public:
  static constexpr const char* name = "ghost walls";
  static constexpr BoundaryHooks hooks = BoundaryHooks::soil_halo | BoundaryHooks::water_halo;

  MirrorWalls(std::vector<WallPlane<Dim, T>> planes, Slip slip) : planes_(std::move(planes)), slip_(slip) {
    if (planes_.size() > 16) throw std::invalid_argument("MirrorWalls: at most 16 planes");
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      auto& p = planes_[k];
      // A zero or non-finite normal would normalise to NaN and mirror every ghost to NaN.
      if (!p.normal.allFinite() || !(p.normal.norm() > T(0)) || !p.point.allFinite())
        throw std::invalid_argument("MirrorWalls: plane " + std::to_string(k) +
                                    " needs a finite point and a finite, non-zero normal");
      p.normal.normalize();
    }
  }

  [[nodiscard]] const std::vector<WallPlane<Dim, T>>& planes() const { return planes_; }
  [[nodiscard]] std::vector<WallPlane<Dim, T>>& planes() { return planes_; }
  [[nodiscard]] Slip slip() const { return slip_; }

  template <class M>
  void soil_halo(M& m) const {
    const Vec<Dim, T> g = m.params.gravity;
    const T g2 = g.squaredNorm();
    // ĝĝᵀ as a 3 × 3 tensor (zero when there is no gravity).
    Mat3<T> gg = Mat3<T>::Zero();
    if (g2 > T(0)) gg.template topLeftCorner<Dim, Dim>() = g * g.transpose() / g2;
    const bool saturated = m.water.owned_size() > 0;
    const T rho_f0 = m.water_eos.reference_density();
    mirror(m, m.soil, m.soil_halo, false,
           [&](auto& set, index_t src, index_t gh, const Mat3<T>& rs, int, const Vec<Dim, T>& dx) {
             const T rho = set.template get<field::Density>(src);
             const T n = set.template get<field::Porosity>(src);
             const T buoyant = saturated ? rho - (T(1) - n) * rho_f0 : rho;
             set.template get<field::EffectiveStress>(gh) =
                 rs * set.template get<field::EffectiveStress>(src) * rs.transpose() - buoyant * g.dot(dx) * gg;
           });
  }

  template <class M>
  void water_halo(M& m) const {
    const Vec<Dim, T> g = m.params.gravity;
    mirror(m, m.water, m.water_halo, true,
           [&](auto& set, index_t src, index_t gh, const Mat3<T>&, int sign, const Vec<Dim, T>& dx) {
             set.template get<field::Pressure>(gh) =
                 T(sign) * hydrostatic_extrapolation(m.water_eos, set.template get<field::Pressure>(src), g.dot(dx));
           });
  }

  /// Pressure at rest a height difference away from water at pressure p, gdx = g·Δx (the work
  /// of gravity per unit mass): dp = ρ̃(p) g·dx integrated by the midpoint rule, so that the
  /// compressibility of the water enters (ρ̃ rather than ρ̃₀: 1 % at 10 m depth for c_f = 97.5
  /// m/s, 25–120 Pa behind the base of the 10 m layer for ghosts 0.25–1.2 m deep) and the
  /// error is third order in Δx. Without gravity it is p itself.
  template <class Eos>
  static T hydrostatic_extrapolation(const Eos& eos, T p, T gdx) {
    if (gdx == T(0)) return p;
    const T mid = p + T(0.5) * eos.density(p) * gdx;
    return p + eos.density(mid) * gdx;
  }

  /// True when `plane` is free-slip for the particles it mirrors (the walls' slip, or its own).
  [[nodiscard]] bool slides(const WallPlane<Dim, T>& plane) const { return slip_ == Slip::free || plane.free_slip; }

  /// Bit k set when plane k is permeable.
  [[nodiscard]] unsigned permeable_mask() const {
    unsigned mask = 0;
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      if (planes_[k].permeable) mask |= 1u << k;
    }
    return mask;
  }

 private:
  // Two passes over the owned particles, both parallel: the first finds the walls each one is
  // near and so how many images it makes, the second writes every image at its place, found
  // by a prefix sum of the counts. The halo comes out in the order of a serial loop (source
  // by source, each source's images in subset order), so it is the same for any number of
  // threads. (Serial, and appended copy by copy, the mirroring was 6 % of the caller's time
  // in a two-thread step of the paper case, the other thread idle; docs/performance.md,
  // "Design choices that matter for speed".)
  // The sources are the owned particles and the halo particles already there that no wall
  // made (planes bit-free: a PeriodicBox's images, when it is listed before the walls), so
  // that a periodic image next to a wall has its mirror image too and the neighbourhood of a
  // particle at the seam of a periodic axis beside a wall is the same as anywhere along it. An
  // image of a halo particle records the owned particle behind it and the composed map.
  template <class M, class Set, class Halo, class Extra>
  void mirror(M& m, Set& set, Halo& halo, bool water, Extra&& extra) const {
    const T reach = m.kernel.support_radius();
    const index_t owned = set.owned_size();
    const index_t n = set.size();
    const std::size_t np = planes_.size();
    const auto& xs = set.template get<field::Position>();
    near_.resize(n);
    first_.resize(n + 1);
    parallel_for(n, [&](index_t i) {
      unsigned near = 0;
      bool outside = false;
      if (i >= owned && halo.planes[i - owned] != 0u) {  // a wall's image: its images are made already
        near_[i] = 0;
        first_[i + 1] = 0;
        return;
      }
      for (std::size_t k = 0; k < np; ++k) {
        const T d = (xs[i] - planes_[k].point).dot(planes_[k].normal);
        if (d < reach) near |= 1u << k;
        outside = outside || d <= T(0);
      }
      if (outside && water) near = 0;  // past a drained plate, on its way out: no image
      near_[i] = near;
      // Every non-empty subset of the near walls: single mirrors and corner images.
      first_[i + 1] = (index_t(1) << std::popcount(near)) - 1;
    });
    first_[0] = 0;
    for (index_t i = 0; i < n; ++i) first_[i + 1] += first_[i];
    const index_t g0 = set.grow_halo(first_[n]);
    const index_t h0 = halo.grow(first_[n]);
    parallel_for(n, [&](index_t i) {
      const unsigned near = near_[i];
      index_t slot = first_[i];
      for (unsigned subset = near; subset != 0; subset = (subset - 1) & near, ++slot) {
        Vec<Dim, T> xg = xs[i];
        Vec<Dim, T> vg = set.template get<field::Velocity>(i);
        Mat<Dim, T> r = Mat<Dim, T>::Identity();
        // The stress' reflection: through the free-slip walls only (a no-slip wall continues it).
        Mat<Dim, T> rs = Mat<Dim, T>::Identity();
        int sign = 1;
        // Shift of the image through the walls that are impermeable to this phase: the
        // hydrostatic/geostatic extrapolation distance (a drained wall flips the sign instead).
        Vec<Dim, T> shift = Vec<Dim, T>::Zero();
        for (std::size_t k = np; k-- > 0;) {  // the last plane first: see the file comment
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
          shift -= T(2) * d * pl.normal;
          Vec<Dim, T> rel = vg - pl.velocity;
          if (slides(pl)) {
            rel -= T(2) * rel.dot(pl.normal) * pl.normal;
            rs = rk * rs;
          } else {
            rel = -rel;
          }
          vg = pl.velocity + rel;
        }
        const index_t g = g0 + slot;
        set.copy_to_halo(g, i, xg);
        set.template get<field::Velocity>(g) = vg;
        extra(set, i, g, embed3<Dim, T>(rs) + corner3<Dim, T>(), sign, shift);
        if (i < owned)
          halo.set(h0 + slot, i, r, subset);
        else
          halo.set(h0 + slot, halo.source[i - owned], Mat<Dim, T>(r * halo.rotation[i - owned]), subset);
      }
    });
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
  // Scratch of the current mirroring (a wall is a value policy; this is workspace): the walls
  // each owned particle is near, and where its first image goes.
  mutable std::vector<unsigned> near_;
  mutable std::vector<index_t> first_;
};

}  // namespace sphmix
