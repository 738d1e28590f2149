#pragma once
/// \file
/// PhaseWalls: ghost walls that can differ between the phases (a free drained surface, a
/// reservoir at a prescribed pressure), and PhaseGhostBox, such walls with contact plates.
///
/// MirrorWalls mirrors both phases through every plane. Two set-ups need more:
///  - a *free, drained surface*: the skeleton has no wall there (it may rise or sink freely,
///    loaded by a traction or not at all), while the pore water meets a drained boundary
///    (p = 0 ghosts);
///  - a *reservoir*: water enters or leaves through a permeable plane held at a prescribed
///    pressure p_w ≠ 0 (a head difference across a column), while the skeleton rests on a
///    contact plate there.
/// Each plane therefore says which phases it mirrors and, when permeable to water, the water
/// pressure on it. The soil planes and the water planes are two MirrorWalls with the same
/// plane numbering (a plane a phase does not see is replaced, for that phase, by one so far
/// away that no particle is near it), because the terms read the halo's plane bits against
/// one permeability mask for both phases (pore-pressure coupling for the soil ghosts, δ-SPH for
/// the water ghosts).
///
/// A prescribed wall pressure: MirrorWalls gives a water ghost made through one permeable
/// plane the pressure −p of its source (the linear extrapolation through p = 0 on the wall);
/// here 2 p_w is added, so the extrapolation passes through p_w instead: exact for a linear
/// pressure profile, e.g. steady seepage. Soil ghosts through such a plane would need the same
/// shift in the pore-pressure coupling's interpolated pressure, which that term does not know:
/// a plane with p_w ≠ 0 must therefore not mirror the soil (the constructor checks).
///
/// A drained free surface (`free_surface`): the skeleton's surface is traction-free there and
/// the pore water drained (p = 0). Without soil ghosts the top soil row has a one-sided
/// support, and the pore-pressure coupling and the drag of the water above it then see soil on
/// one side only while the water (mirrored) sees a full support: in a seeping column this
/// choked the outflow (a pressure drop of 3 times the Darcy gradient across the top rows,
/// growing with time). Here the soil is mirrored too, with the antisymmetric stress
/// σ_g = −σ (σ passes through zero on the plane: σ·n = 0, exact for a stress that is linear
/// there) and its source's velocity (∂v/∂n = 0, so the surface may rise or sink), and as a
/// drained plane its soil ghosts' interpolated pore pressure changes sign (as the coupling
/// does for every permeable plane). The plane can follow the surface (set_plane_point).
///
/// Outflow: with a positive `removal_distance`, water that has passed a drained water plane by
/// more than that distance is removed after each step and its mass accounted for, as a porous
/// plate does (past the plane it makes no ghosts and is no longer part of the body).

#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/boundary/plate.hpp>

#include <bit>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sphmix {

namespace detail {
/// Removes the water particles that have passed a permeable water plane of `walls` by at least
/// `removal` (they have left the body) and returns their mass.
template <class M, class Walls, class T>
T remove_passed_water(M& m, const Walls& walls, T removal) {
  const auto& xw = m.water.template get<field::Position>();
  const auto& mw = m.water.template get<field::Mass>();
  T removed = T(0);
  m.water.remove_if([&](index_t a) {
    for (const auto& w : walls) {
      if (!w.water || !w.plane.permeable) continue;
      if ((xw[a] - w.plane.point).dot(w.plane.normal.normalized()) <= -removal) {
        removed += mw[a];
        return true;
      }
    }
    return false;
  });
  return removed;
}

/// Soil ghosts made through a free surface (the planes of `free` among `walls_of_soil`'s):
/// rebuilt from their source by walking the planes that made them, as MirrorWalls does (in its
/// order, with the stress reflected through the free-slip walls only), with the free planes
/// flipping the stress' sign (and leaving the velocity and the geostatic shift alone) instead
/// of reflecting. Ghosts from `first` on are those the walls have just made.
template <class M, int Dim, class T>
void free_surface_ghosts(M& m, index_t first, const MirrorWalls<Dim, T>& walls_of_soil, unsigned free) {
  const index_t owned = m.soil.owned_size();
  const Vec<Dim, T> g = m.params.gravity;
  const T g2 = g.squaredNorm();
  Mat3<T> gg = Mat3<T>::Zero();
  if (g2 > T(0)) gg.template topLeftCorner<Dim, Dim>() = g * g.transpose() / g2;
  const T rho_f0 = m.water_eos.reference_density();
  const bool saturated = m.water.owned_size() > 0;
  const auto& walls = walls_of_soil.planes();
  for (index_t gh = first; gh < m.soil.size(); ++gh) {
    const unsigned bits = m.soil_halo.planes[gh - owned];
    if (!(bits & free)) continue;
    const index_t src = m.soil_halo.source[gh - owned];
    Vec<Dim, T> x = m.soil.template get<field::Position>(src);
    Vec<Dim, T> v = m.soil.template get<field::Velocity>(src);
    Mat<Dim, T> r = Mat<Dim, T>::Identity();
    Vec<Dim, T> shift = Vec<Dim, T>::Zero();
    T sign = T(1);
    for (std::size_t k = walls.size(); k-- > 0;) {
      if (!(bits & (1u << k))) continue;
      const auto& pl = walls[k];
      const T d = (x - pl.point).dot(pl.normal);
      x -= T(2) * d * pl.normal;
      if (free & (1u << k)) {
        sign = -sign;
        continue;
      }
      shift -= T(2) * d * pl.normal;
      Vec<Dim, T> rel = v - pl.velocity;
      if (walls_of_soil.slides(pl)) {
        rel -= T(2) * rel.dot(pl.normal) * pl.normal;
        r = (Mat<Dim, T>::Identity() - T(2) * pl.normal * pl.normal.transpose()) * r;
      } else {
        rel = -rel;
      }
      v = pl.velocity + rel;
    }
    Mat3<T> r3 = Mat3<T>::Identity();
    r3.template topLeftCorner<Dim, Dim>() = r;
    const T rho = m.soil.template get<field::Density>(src);
    const T n = m.soil.template get<field::Porosity>(src);
    const T buoyant = saturated ? rho - (T(1) - n) * rho_f0 : rho;
    m.soil.template get<field::Velocity>(gh) = v;
    m.soil.template get<field::EffectiveStress>(gh) =
        sign * (r3 * m.soil.template get<field::EffectiveStress>(src) * r3.transpose() - buoyant * g.dot(shift) * gg);
    // The halo map keeps the full reflection: it carries geometric fields (kernel corrections).
  }
}
}  // namespace detail

template <int Dim, Scalar T = double>
struct PhasePlane {
  WallPlane<Dim, T> plane;  ///< position, inward normal, velocity; `permeable` = drained for water
  bool soil = true;         ///< mirrors the skeleton (a wall for the soil)
  bool water = true;        ///< mirrors the water
  T pressure = T(0);        ///< water pressure on a permeable plane [Pa]
  /// For the soil: a traction-free surface rather than a wall (needs `soil` and a permeable
  /// plane, i.e. a drained free surface of the mixture).
  bool free_surface = false;
};

template <int Dim, Scalar T = double>
class PhaseWalls {
 public:
  static constexpr const char* name = "phase walls";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::soil_halo | BoundaryHooks::water_halo | BoundaryHooks::after_step;

  PhaseWalls(const std::vector<PhasePlane<Dim, T>>& planes, Slip slip, T removal_distance = T(0))
      : planes_(planes),
        soil_(select(planes, true), slip),
        water_(select(planes, false), slip),
        removal_(removal_distance) {
    if (!(removal_distance >= T(0)))
      throw std::invalid_argument("PhaseWalls: the removal distance must be >= 0 (0: no removal)");
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      const auto& p = planes_[k];
      if (!p.soil && !p.water)
        throw std::invalid_argument("PhaseWalls: plane " + std::to_string(k) + " mirrors no phase");
      check_pressure(k, p.pressure);
      if (p.plane.permeable) permeable_ |= 1u << k;
      if (p.free_surface) {
        if (!p.soil || !p.plane.permeable)
          throw std::invalid_argument("PhaseWalls: plane " + std::to_string(k) +
                                      " is a free surface: it must mirror the soil and be permeable (drained)");
        free_ |= 1u << k;
      }
    }
  }

  [[nodiscard]] const MirrorWalls<Dim, T>& soil_walls() const { return soil_; }
  [[nodiscard]] const MirrorWalls<Dim, T>& water_walls() const { return water_; }
  /// Changes the prescribed water pressure of plane `k` (its index in the constructor's list) [Pa].
  void set_pressure(std::size_t k, T p) {
    if (k >= planes_.size()) throw std::out_of_range("PhaseWalls::set_pressure: no plane " + std::to_string(k));
    check_pressure(k, p);
    planes_[k].pressure = p;
  }
  [[nodiscard]] T pressure(std::size_t k) const { return planes_.at(k).pressure; }
  /// Moves plane `k` (for both phases that see it) through `point`, e.g. a free surface
  /// following the skeleton.
  void set_plane_point(std::size_t k, const Vec<Dim, T>& point) {
    if (k >= planes_.size()) throw std::out_of_range("PhaseWalls::set_plane_point: no plane " + std::to_string(k));
    planes_[k].plane.point = point;
    if (planes_[k].soil) soil_.planes()[k].point = point;
    if (planes_[k].water) water_.planes()[k].point = point;
  }
  [[nodiscard]] const WallPlane<Dim, T>& plane(std::size_t k) const { return planes_.at(k).plane; }
  /// Water mass removed after passing a drained water plane [kg, or kg/m in 2-D].
  [[nodiscard]] T removed_water_mass() const { return removed_; }

  template <class M>
  void soil_halo(M& m) const {
    const index_t first = m.soil.size();
    soil_.soil_halo(m);
    m.permeable_planes = permeable_;
    if (free_ != 0u) detail::free_surface_ghosts(m, first, soil_, free_);
  }

  template <class M>
  void water_halo(M& m) const {
    const index_t first = m.water.size();
    water_.water_halo(m);
    auto& p = m.water.template get<field::Pressure>();
    const index_t owned = m.water.owned_size();
    for (index_t g = first; g < m.water.size(); ++g) {
      const unsigned bits = m.water_halo.planes[g - owned];
      for (std::size_t k = 0; k < planes_.size(); ++k) {
        if ((bits & (1u << k)) && planes_[k].plane.permeable) p[g] += T(2) * planes_[k].pressure;
      }
    }
  }

  template <class M>
  void after_step(M& m, T) {
    if (removal_ <= T(0)) return;
    removed_ += detail::remove_passed_water(m, planes_, removal_);
  }

 private:
  void check_pressure(std::size_t k, T p) const {
    const auto& pl = planes_[k];
    if (p != T(0) && (!pl.plane.permeable || !pl.water || pl.soil)) {
      throw std::invalid_argument("PhaseWalls: plane " + std::to_string(k) +
                                  " cannot hold a water pressure: it must be permeable, mirror the water and not the "
                                  "soil (the pore-pressure coupling extrapolates soil ghosts through p = 0 only)");
    }
  }
  // The planes one phase sees; the others are moved out of reach, keeping their numbers.
  static std::vector<WallPlane<Dim, T>> select(const std::vector<PhasePlane<Dim, T>>& planes, bool soil) {
    std::vector<WallPlane<Dim, T>> out;
    for (const auto& p : planes) {
      WallPlane<Dim, T> w = p.plane;
      if (!(soil ? p.soil : p.water)) w.point -= T(1e30) * w.normal.normalized();
      out.push_back(w);
    }
    return out;
  }

  std::vector<PhasePlane<Dim, T>> planes_;
  MirrorWalls<Dim, T> soil_;
  MirrorWalls<Dim, T> water_;
  unsigned permeable_ = 0;
  unsigned free_ = 0;
  T removal_ = T(0);
  T removed_ = T(0);
};

/// PhaseWalls with rigid plates (contact, servo, drainage) as further mirror planes, as GhostBox
/// combines MirrorWalls with plates: the plates' planes follow them every evaluation, both
/// phases see them, and their corner images with the walls exist. Needed where a set-up has a
/// plate and a plane that only one phase sees, e.g. Mandel's problem: servo plates on top, a
/// drained free side (a permeable plane for the water, no wall for the skeleton). A wall may be
/// a drained free surface (PhasePlane::free_surface), made as PhaseWalls makes it: the box
/// builders' face::free_surface() of a saturated box is such a wall.
///
/// Water that has passed a drained wall (not a plate: a porous plate removes its own) by more
/// than `removal_distance` is removed and its mass accounted for, as a porous plate does:
/// past the plane it makes no ghosts and is no longer part of the body.
template <int Dim, Scalar T = double>
class PhaseGhostBox {
 public:
  static constexpr const char* name = "phase ghost box";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::soil_halo | BoundaryHooks::water_halo | BoundaryHooks::after_evaluate | BoundaryHooks::contact |
      BoundaryHooks::constrain_predicted | BoundaryHooks::after_step | BoundaryHooks::on_reorder;

  PhaseGhostBox(const std::vector<PhasePlane<Dim, T>>& walls, std::vector<Plate<Dim, T>> plates, Slip slip,
                T removal_distance)
      : walls_(walls),
        plates_(std::move(plates)),
        soil_(planes_for(walls, plates_, true), slip),
        water_(planes_for(walls, plates_, false), slip),
        removal_(removal_distance) {
    if (walls_.size() + plates_.size() > 16) throw std::invalid_argument("PhaseGhostBox: at most 16 planes");
    if (!(removal_distance > T(0))) throw std::invalid_argument("PhaseGhostBox: the removal distance must be positive");
    for (std::size_t k = 0; k < walls_.size(); ++k) {
      const auto& p = walls_[k];
      if (!p.soil && !p.water)
        throw std::invalid_argument("PhaseGhostBox: wall " + std::to_string(k) + " mirrors no phase");
      if (p.pressure != T(0)) {
        throw std::invalid_argument("PhaseGhostBox: wall " + std::to_string(k) +
                                    " has a prescribed water pressure; only drained (p = 0) walls are supported here");
      }
      if (p.plane.permeable) permeable_ |= 1u << k;
      if (p.free_surface) {
        if (!p.soil || !p.plane.permeable)
          throw std::invalid_argument("PhaseGhostBox: wall " + std::to_string(k) +
                                      " is a free surface: it must mirror the soil and be permeable (drained)");
        free_ |= 1u << k;
      }
    }
    for (std::size_t k = 0; k < plates_.size(); ++k)
      if (plates_[k].ghost_plane().permeable) permeable_ |= 1u << (walls_.size() + k);
  }

  [[nodiscard]] std::vector<Plate<Dim, T>>& plates() { return plates_; }
  [[nodiscard]] const std::vector<Plate<Dim, T>>& plates() const { return plates_; }
  /// Water mass removed after passing a drained wall [kg, or kg/m in 2-D].
  [[nodiscard]] T removed_water_mass() const { return removed_; }

  template <class M>
  void soil_halo(M& m) {
    sync_planes();
    const index_t first = m.soil.size();
    soil_.soil_halo(m);
    m.permeable_planes = permeable_;
    if (free_ != 0u) detail::free_surface_ghosts(m, first, soil_, free_);
  }
  template <class M>
  void water_halo(M& m) const {
    water_.water_halo(m);
  }
  template <class M>
  void after_evaluate(M& m) {
    for (std::size_t k = 0; k < plates_.size(); ++k) plates_[k].measure_ghost_force(m, 1u << (walls_.size() + k));
  }
  template <class M>
  void contact(M& m, T dt) {
    for (auto& p : plates_) p.contact(m, dt);
  }
  template <class M>
  void constrain_predicted(M& m, T span) const {
    for (const auto& p : plates_) p.constrain_predicted(m, span);
  }
  template <class M>
  void after_step(M& m, T dt) {
    for (auto& p : plates_) p.after_step(m, dt);
    removed_ += detail::remove_passed_water(m, walls_, removal_);
  }
  /// The plates' contact rows follow a reorder of the particles (new_index[old]), as in
  /// GhostBox: without it a sort (SteppingPolicyWith::sort_threshold) left the rows on the
  /// particles that took the old indices.
  template <class M>
  void on_reorder(const M& m, const std::vector<index_t>& soil_new_index, const std::vector<index_t>& water_new_index) {
    for (auto& p : plates_) p.on_reorder(m, soil_new_index, water_new_index);
  }

 private:
  static std::vector<WallPlane<Dim, T>> planes_for(const std::vector<PhasePlane<Dim, T>>& walls,
                                                   const std::vector<Plate<Dim, T>>& plates, bool soil) {
    std::vector<WallPlane<Dim, T>> out;
    for (const auto& p : walls) {
      WallPlane<Dim, T> w = p.plane;
      // A plane this phase does not see moves out of reach, keeping its number (the terms
      // read the halo's plane bits against one permeability mask for both phases).
      if (!(soil ? p.soil : p.water)) w.point -= T(1e30) * w.normal.normalized();
      out.push_back(w);
    }
    for (const auto& p : plates) out.push_back(p.ghost_plane());
    return out;
  }
  void sync_planes() {
    for (std::size_t k = 0; k < plates_.size(); ++k) {
      soil_.planes()[walls_.size() + k] = plates_[k].ghost_plane();
      water_.planes()[walls_.size() + k] = plates_[k].ghost_plane();
    }
  }

  std::vector<PhasePlane<Dim, T>> walls_;
  std::vector<Plate<Dim, T>> plates_;
  MirrorWalls<Dim, T> soil_;
  MirrorWalls<Dim, T> water_;
  unsigned permeable_ = 0;
  unsigned free_ = 0;  // walls that are drained free surfaces (PhasePlane::free_surface)
  T removal_;
  T removed_ = T(0);
};

}  // namespace sphmix
