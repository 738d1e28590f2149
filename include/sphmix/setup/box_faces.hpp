#pragma once
/// \file
/// The boundaries of an axis-aligned box given face by face: each of its 2·Dim faces is a wall
/// (free-slip or no-slip, impermeable or drained), a servo-controlled plate carrying a
/// prescribed normal traction (porous or not), a free surface, or periodic (both faces of an
/// axis). `make_box_boundaries` turns the list into one PhaseGhostBox (boundary/phase_walls.hpp)
/// whose planes lie on the box's faces, with the plates' servos matched to the materials
/// (setup/servo.hpp). With periodic axes, `make_periodic_box_boundaries` puts a PeriodicBox
/// (boundary/periodic.hpp) in front of it, so that the walls and plates mirror its images
/// too (`PeriodicBoxBoundaries`).
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/boundary/phase_walls.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/setup/servo.hpp>
#include <sphmix/step/stepping.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sphmix {

enum class FaceType { wall, plate, free_surface, periodic };

/// The boundary pack of a stepping policy whose boundaries are one box given by its faces.
template <int Dim>
using BoxBoundaries = Boundaries<PhaseGhostBox<Dim>>;
/// The same with periodic axes: the periodic images first, then the box's walls and plates.
template <int Dim>
using PeriodicBoxBoundaries = Boundaries<PeriodicBox<Dim>, PhaseGhostBox<Dim>>;

/// What one face of the box is. Build it with the functions of namespace `face`.
struct FaceSpec {
  FaceType type = FaceType::wall;
  bool no_slip = false;  ///< wall: the skeleton sticks to it (else it slides freely)
  /// wall or plate: the water drains through it (p = 0 on it) and a porous plate lets the
  /// water pass; free surface of a saturated box: always drained.
  bool drained = false;
  std::function<double(double)> traction;  ///< plate: compressive normal stress σ_g(t) [Pa]
  double friction = 0.0;                   ///< plate: Coulomb friction coefficient with the soil, ≥ 0
  double penetration_factor = 0.01;        ///< plate: ς in [0, 1) (boundary/plate.hpp)
};

namespace face {
/// An impermeable wall (or a drained one): ghost particles mirror both phases through it.
inline FaceSpec wall(bool no_slip = false, bool drained = false) {
  return {FaceType::wall, no_slip, drained, {}, 0.0, 0.01};
}
/// A rigid plate under servo control that holds the normal traction σ_g(t) (compressive
/// positive) on the box; `porous` lets the water pass (a drained loading plate).
inline FaceSpec plate(std::function<double(double)> traction, bool porous = true, double friction = 0.0) {
  return {FaceType::plate, false, porous, std::move(traction), friction, 0.01};
}
/// A plate holding a constant traction σ [Pa].
inline FaceSpec plate(double traction, bool porous = true, double friction = 0.0) {
  return plate([traction](double) { return traction; }, porous, friction);
}
/// No wall: the skeleton's surface is traction-free (and, with water, drained: p = 0).
inline FaceSpec free_surface() { return {FaceType::free_surface, false, true, {}, 0.0, 0.01}; }
/// Periodic: particles leaving through this face come back through the opposite one, which
/// must be periodic too. Needs make_periodic_box_boundaries.
inline FaceSpec periodic() { return {FaceType::periodic, false, false, {}, 0.0, 0.01}; }
}  // namespace face

/// The faces of a box, numbered 2·axis + side (side 0 the lower face, 1 the upper). All are
/// free-slip impermeable walls until set.
template <int Dim>
struct BoxFaces {
  std::array<FaceSpec, 2 * Dim> faces{};

  FaceSpec& lower(int axis) { return faces.at(index(axis, 0)); }
  FaceSpec& upper(int axis) { return faces.at(index(axis, 1)); }
  [[nodiscard]] const FaceSpec& lower(int axis) const { return faces.at(index(axis, 0)); }
  [[nodiscard]] const FaceSpec& upper(int axis) const { return faces.at(index(axis, 1)); }
  /// Every face but the top (the upper face of the last axis) set to `f`, e.g. a container.
  void sides_and_base(const FaceSpec& f) {
    for (std::size_t k = 0; k + 1 < faces.size(); ++k) faces[k] = f;
  }

  static std::size_t index(int axis, int side) {
    if (axis < 0 || axis >= Dim)
      throw std::out_of_range("BoxFaces: axis " + std::to_string(axis) + " is not in [0, " + std::to_string(Dim) + ")");
    return std::size_t(2 * axis + side);
  }
};

namespace detail::box {
inline std::string face_name(int dim, std::size_t k) {
  static const char* axes = "xyz";
  return std::string(k % 2 == 0 ? "lower " : "upper ") + axes[k / 2] + " face" +
         (dim == int(k / 2) + 1 ? (k % 2 == 0 ? " (the base)" : " (the top)") : "");
}

// The axes whose faces are periodic; one periodic face without its opposite is an error.
template <int Dim>
std::array<bool, Dim> periodic_axes(const BoxFaces<Dim>& faces) {
  std::array<bool, Dim> axes{};
  for (int d = 0; d < Dim; ++d) {
    const bool lo = faces.lower(d).type == FaceType::periodic, hi = faces.upper(d).type == FaceType::periodic;
    if (lo != hi)
      throw std::invalid_argument("make_box_boundaries: the " + face_name(Dim, std::size_t(2 * d + (lo ? 0 : 1))) +
                                  " is periodic, but the opposite face is not");
    axes[std::size_t(d)] = lo;
  }
  return axes;
}

template <int Dim>
PhaseGhostBox<Dim> make_faces(const BoxFaces<Dim>& faces, const BoxLattice<Dim>& box, const SoilMaterial& soil,
                              const WaterMaterial* water, double dt) {
  using V = Vec<Dim, double>;
  if (!box.lo.allFinite() || !box.hi.allFinite() || !((box.hi - box.lo).minCoeff() > 0))
    throw std::invalid_argument("make_box_boundaries: the box needs finite corners with lo < hi on every axis");
  if (!(box.spacing > 0) || !std::isfinite(box.spacing))
    throw std::invalid_argument("make_box_boundaries: the spacing must be finite and > 0");
  validate(soil);
  if (water != nullptr) validate(*water);
  std::vector<PhasePlane<Dim>> walls;
  std::vector<Plate<Dim>> plates;
  bool any_no_slip = false;
  for (std::size_t k = 0; k < faces.faces.size(); ++k) any_no_slip |= faces.faces[k].no_slip;
  for (std::size_t k = 0; k < faces.faces.size(); ++k) {
    const FaceSpec& f = faces.faces[k];
    const int axis = int(k / 2);
    const bool upper = k % 2 == 1;
    const std::string where = "make_box_boundaries: the " + face_name(Dim, k);
    V point = box.lo, normal = V::Unit(axis);
    if (upper) {
      point = box.hi;
      normal = -normal;
    }
    if (water == nullptr && f.drained && f.type != FaceType::free_surface)
      throw std::invalid_argument(where + " is drained, but the box has no water");
    switch (f.type) {
      case FaceType::wall: {
        WallPlane<Dim> plane{point, normal};
        plane.permeable = f.drained;
        plane.free_slip = !f.no_slip;
        walls.push_back({plane, true, water != nullptr});
        break;
      }
      case FaceType::free_surface: {
        if (f.no_slip) throw std::invalid_argument(where + " is a free surface; it cannot be no-slip");
        // Dry: nothing to mirror. Saturated: a drained free surface (PhasePlane::free_surface).
        if (water != nullptr) {
          WallPlane<Dim> plane{point, normal};
          plane.permeable = true;
          PhasePlane<Dim> p{plane, true, true};
          p.free_surface = true;
          walls.push_back(p);
        }
        break;
      }
      case FaceType::periodic:
        break;  // no plane: the PeriodicBox in front makes the images
      case FaceType::plate: {
        if (!f.traction) throw std::invalid_argument(where + " is a plate without a traction");
        if (f.no_slip)
          throw std::invalid_argument(where + " is a plate: its tangential traction is its friction, not no-slip");
        if (!(f.friction >= 0) || !std::isfinite(f.friction))
          throw std::invalid_argument(where + ": the plate's friction must be finite and >= 0");
        if (!(f.penetration_factor >= 0 && f.penetration_factor < 1))
          throw std::invalid_argument(where + ": the plate's penetration factor must be in [0, 1)");
        if (!(dt > 0) || !std::isfinite(dt))
          throw std::invalid_argument(where + " is a servo plate: its gain needs the time step (dt > 0)");
        const double sigma0 = f.traction(0.0);
        if (!std::isfinite(sigma0))
          throw std::invalid_argument(where + ": the plate's traction at t = 0 is not finite");
        typename Plate<Dim>::Options o;
        o.point = point;
        o.normal = normal;
        o.area = 1.0;
        for (int d = 0; d < Dim; ++d)
          if (d != axis) o.area *= box.hi[d] - box.lo[d];
        o.contact_distance = 0.5 * box.spacing;
        o.penetration_factor = f.penetration_factor;
        o.friction = f.friction;
        o.porous = f.drained;
        o.target = f.traction;
        const double height = box.hi[axis] - box.lo[axis];
        if (water != nullptr)
          set_matched_servo<Dim>(o, soil, *water, height, box.spacing, dt);
        else
          set_matched_servo<Dim>(o, soil, height, box.spacing, dt);
        plates.emplace_back(o);
        break;
      }
    }
  }
  // Water that has left through a drained wall by more than a spacing is no longer part of
  // the body (PhaseGhostBox removes it).
  return PhaseGhostBox<Dim>(walls, std::move(plates), any_no_slip ? Slip::none : Slip::free, box.spacing);
}

// A box without periodic faces; a periodic one here would silently be left open.
template <int Dim>
void require_no_periodic(const BoxFaces<Dim>& faces) {
  for (std::size_t k = 0; k < faces.faces.size(); ++k)
    if (faces.faces[k].type == FaceType::periodic)
      throw std::invalid_argument("make_box_boundaries: the " + face_name(Dim, k) +
                                  " is periodic: build the boundaries with make_periodic_box_boundaries "
                                  "(PeriodicBoxBoundaries), which adds the periodic images");
}
}  // namespace detail::box

/// The boundaries of a saturated box (make_saturated_box) given face by face. `dt` is the time
/// step the plates' servos are matched to (matched_servo_gain); it is needed only when a face
/// is a plate. Throws std::invalid_argument naming the face for a face that cannot be built
/// (a plate without a traction, a no-slip free surface or plate, a periodic face: see
/// make_periodic_box_boundaries, ...).
template <int Dim>
PhaseGhostBox<Dim> make_box_boundaries(const BoxFaces<Dim>& faces, const BoxLattice<Dim>& box,
                                       const SoilMaterial& soil, const WaterMaterial& water, double dt = 0.0) {
  detail::box::require_no_periodic(faces);
  return detail::box::make_faces<Dim>(faces, box, soil, &water, dt);
}

/// The same for a dry box (make_dry_box): no face may be drained, and the servos are matched to
/// the skeleton alone.
template <int Dim>
PhaseGhostBox<Dim> make_box_boundaries(const BoxFaces<Dim>& faces, const BoxLattice<Dim>& box,
                                       const SoilMaterial& soil, double dt = 0.0) {
  detail::box::require_no_periodic(faces);
  return detail::box::make_faces<Dim>(faces, box, soil, nullptr, dt);
}

/// The boundaries of a box with periodic axes (face::periodic on both faces of each), of a
/// saturated box: the PeriodicBox over the box's extent, then the other faces as
/// make_box_boundaries builds them. A plate's area is the box's extent across it.
template <int Dim>
PeriodicBoxBoundaries<Dim> make_periodic_box_boundaries(const BoxFaces<Dim>& faces, const BoxLattice<Dim>& box,
                                                        const SoilMaterial& soil, const WaterMaterial& water,
                                                        double dt = 0.0) {
  const std::array<bool, Dim> axes = detail::box::periodic_axes(faces);
  PhaseGhostBox<Dim> walls = detail::box::make_faces<Dim>(faces, box, soil, &water, dt);
  return PeriodicBoxBoundaries<Dim>(PeriodicBox<Dim>(box.lo, box.hi, axes), std::move(walls));
}

/// The same for a dry box.
template <int Dim>
PeriodicBoxBoundaries<Dim> make_periodic_box_boundaries(const BoxFaces<Dim>& faces, const BoxLattice<Dim>& box,
                                                        const SoilMaterial& soil, double dt = 0.0) {
  const std::array<bool, Dim> axes = detail::box::periodic_axes(faces);
  PhaseGhostBox<Dim> walls = detail::box::make_faces<Dim>(faces, box, soil, nullptr, dt);
  return PeriodicBoxBoundaries<Dim>(PeriodicBox<Dim>(box.lo, box.hi, axes), std::move(walls));
}

}  // namespace sphmix
