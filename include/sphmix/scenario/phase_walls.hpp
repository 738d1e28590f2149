#pragma once
/// \file
/// PhaseWalls: ghost walls that can differ between the phases, for the verification cases.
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

#include <sphmix/boundary/mirror_wall.hpp>

#include <bit>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
struct PhasePlane {
  WallPlane<Dim, T> plane;  ///< position, inward normal, velocity; `permeable` = drained for water
  bool soil = true;         ///< mirrors the skeleton (a wall for the soil)
  bool water = true;        ///< mirrors the water
  T pressure = T(0);        ///< water pressure on a permeable plane [Pa]
};

template <int Dim, Scalar T = double>
class PhaseWalls {
 public:
  static constexpr const char* name = "phase walls";

  PhaseWalls(const std::vector<PhasePlane<Dim, T>>& planes, Slip slip)
      : planes_(planes), soil_(select(planes, true), slip), water_(select(planes, false), slip) {
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      const auto& p = planes_[k];
      if (!p.soil && !p.water) throw std::invalid_argument("PhaseWalls: plane " + std::to_string(k) + " mirrors no phase");
      check_pressure(k, p.pressure);
      if (p.plane.permeable) permeable_ |= 1u << k;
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

  template <class M>
  void soil_halo(M& m) const {
    soil_.soil_halo(m);
    m.permeable_planes = permeable_;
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
};

}  // namespace sphmix
