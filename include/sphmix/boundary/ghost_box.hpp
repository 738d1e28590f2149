#pragma once
/// \file
/// GhostBox: fixed ghost walls plus rigid plates (contact, servo, drainage) that are mirror
/// planes too, in one boundary handler, so that corner images between a wall and a plate
/// exist and the plates' positions feed the ghosts every evaluation.

#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/boundary/plate.hpp>

#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
class GhostBox {
 public:
  static constexpr const char* name = "ghost box";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::soil_halo | BoundaryHooks::water_halo | BoundaryHooks::after_evaluate | BoundaryHooks::contact |
      BoundaryHooks::constrain_predicted | BoundaryHooks::after_step | BoundaryHooks::on_reorder;

  GhostBox(std::vector<WallPlane<Dim, T>> walls, std::vector<Plate<Dim, T>> plates, Slip slip)
      : fixed_(walls.size()), walls_(with_plates(std::move(walls), plates), slip), plates_(std::move(plates)) {}

  [[nodiscard]] std::vector<Plate<Dim, T>>& plates() { return plates_; }
  [[nodiscard]] const std::vector<Plate<Dim, T>>& plates() const { return plates_; }
  [[nodiscard]] const MirrorWalls<Dim, T>& walls() const { return walls_; }

  template <class M>
  void soil_halo(M& m) {
    sync_planes();
    walls_.soil_halo(m);
    m.permeable_planes = walls_.permeable_mask();
  }
  template <class M>
  void water_halo(M& m) const {
    walls_.water_halo(m);
  }
  template <class M>
  void after_evaluate(M& m) {
    for (std::size_t k = 0; k < plates_.size(); ++k) plates_[k].measure_ghost_force(m, 1u << (fixed_ + k));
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
  }
  template <class M>
  void on_reorder(const M& m, const std::vector<index_t>& soil_new_index, const std::vector<index_t>& water_new_index) {
    for (auto& p : plates_) p.on_reorder(m, soil_new_index, water_new_index);
  }

 private:
  static std::vector<WallPlane<Dim, T>> with_plates(std::vector<WallPlane<Dim, T>> walls,
                                                    const std::vector<Plate<Dim, T>>& plates) {
    for (const auto& p : plates) walls.push_back(p.ghost_plane());
    return walls;
  }
  void sync_planes() {
    for (std::size_t k = 0; k < plates_.size(); ++k) walls_.planes()[fixed_ + k] = plates_[k].ghost_plane();
  }

  std::size_t fixed_;
  MirrorWalls<Dim, T> walls_;
  std::vector<Plate<Dim, T>> plates_;
};

}  // namespace sphmix
