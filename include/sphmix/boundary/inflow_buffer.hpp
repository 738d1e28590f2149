#pragma once
/// \file
/// InflowBuffer: an open water boundary at a prescribed pressure (a reservoir), the standard
/// SPH inlet/outlet buffer. Water particles are Lagrangian: a mirror plane can hold a
/// pressure on its ghosts but cannot supply water, so a column fed through such a plane loses
/// mass and pressure once flow starts. Here the reservoir is made of owned water particles,
/// `layers` rows of them on the far side of the plane (enough to fill the kernel support of
/// the first fluid row), which
///  - take the pressure of the linear extrapolation through p_b on the plane,
///    p = 2 p_b − p̂(x_m), with p̂ a first-order moving-least-squares fit of the fluid pressure
///    at the mirror point x_m of the buffer particle: exact for a linear profile (hydrostatic
///    or steady seepage), so that p = p_b on the plane in the SPH sense, and a buffer that
///    answers a fluid pressure deficit with a raised pressure behind it (the same antisymmetric
///    condition a drained mirror plane imposes with p_b = 0); and the density n ρ̃(p) that goes
///    with that pressure (n interpolated from the soil as for every water particle);
///  - move with the mean normal velocity (and acceleration) of the first fluid row, so that
///    they neither compress nor stretch the fluid they feed, and the drag and viscous pairs
///    they take part in see the flow continuing;
///  - become fluid when they cross the plane: every buffer particle is simply a water particle
///    on the far side, so nothing has to be relabelled. Each column of the buffer is topped up
///    behind (a new particle one spacing below its lowest one once that one has risen by half
///    a spacing) and trimmed (particles deeper than `layers` spacings are removed, for flow out
///    of the column into the reservoir), so that the buffer stays `layers` rows deep.
/// The plane itself is not a mirror for the water: the buffer particles are its neighbours.
/// The skeleton needs its own wall there (e.g. a mirror plane for the soil only and a contact
/// plate that holds it), and the buffer particles then interpolate their porosity from the
/// soil's ghosts: the reservoir side is porous medium continuing with the flow, which is what
/// the first fluid row must see.
///
/// Use: construct, call fill(m) once on the initial state (after its pressures are set), put
/// the handler before any handler that copies water fields into the halo (water_halo order),
/// and set the plane pressure with set_pressure() as the run goes.

#include <sphmix/boundary/concepts.hpp>
#include <sphmix/physics/mixture.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
class InflowBuffer {
 public:
  static constexpr const char* name = "inflow buffer";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::water_halo | BoundaryHooks::after_evaluate | BoundaryHooks::constrain |
      BoundaryHooks::constrain_predicted | BoundaryHooks::after_step;
  using vec = Vec<Dim, T>;

  struct Options {
    vec point = vec::Zero();    ///< a point of the inflow plane [m]
    vec normal = vec::UnitY();  ///< unit normal into the fluid
    T spacing = T(0);           ///< lattice spacing Δd of the buffer [m]
    int layers = 0;             ///< rows of buffer particles; 0: enough to cover the kernel support
    T pressure = T(0);          ///< p_b on the plane [Pa]
  };

  explicit InflowBuffer(Options o) : o_(std::move(o)) {
    if (!(o_.normal.norm() > T(0))) throw std::invalid_argument("InflowBuffer: the normal must be non-zero");
    o_.normal.normalize();
    if (!(o_.spacing > T(0))) throw std::invalid_argument("InflowBuffer: the spacing must be positive");
    if (o_.layers < 0) throw std::invalid_argument("InflowBuffer: the number of layers must be >= 0");
    basis();
  }

  [[nodiscard]] const Options& options() const { return o_; }
  /// The prescribed pressure on the plane [Pa].
  void set_pressure(T p) { o_.pressure = p; }
  [[nodiscard]] T pressure() const { return o_.pressure; }
  /// Rows of buffer particles in use.
  [[nodiscard]] int layers() const { return layers_; }
  /// Water mass created behind the buffer so far [kg, or kg/m in 2-D].
  [[nodiscard]] T created_mass() const { return created_; }
  /// Water mass removed from the deep end of the buffer (outflow into the reservoir).
  [[nodiscard]] T removed_mass() const { return removed_; }
  /// Mean normal velocity the buffer moved with in the last step [m/s].
  [[nodiscard]] T velocity() const { return v_row_; }
  /// Signed distance of x from the plane, positive on the fluid side.
  [[nodiscard]] T distance(const vec& x) const { return (x - o_.point).dot(o_.normal); }

  /// Creates the buffer below the first fluid row of `m`: for every owned water particle within
  /// one spacing of the plane on the fluid side, `layers` copies one, two, ... spacings behind
  /// it, with the pressure extrapolated linearly from the fluid through p_b (as every
  /// evaluation does) and masses from that pressure, n ρ̃(p) Δd^Dim with the copied particle's
  /// porosity. Call once, before the first step.
  template <class M>
  void fill(M& m) {
    layers_ = o_.layers > 0 ? o_.layers : int(std::ceil(m.kernel.support_radius() / o_.spacing - T(1e-9)));
    if (m.water.halo_size() != 0) throw std::logic_error("InflowBuffer::fill: clear the halo first");
    auto& ids = m.water.template get<field::GlobalId>();
    for (index_t a = 0; a < m.water.owned_size(); ++a) next_id_ = std::max<global_id_t>(next_id_, ids[a] + 1);
    for (index_t i = 0; i < m.soil.owned_size(); ++i)
      next_id_ = std::max<global_id_t>(next_id_, m.soil.template get<field::GlobalId>(i) + 1);
    std::vector<index_t> first;
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const T s = distance(m.water.template get<field::Position>(a));
      if (s >= T(0) && s < o_.spacing) first.push_back(a);
      if (s < T(0)) throw std::invalid_argument("InflowBuffer::fill: water particle already behind the inflow plane");
    }
    if (first.empty()) throw std::invalid_argument("InflowBuffer::fill: no water within one spacing of the plane");
    const T vol = std::pow(o_.spacing, Dim);
    for (index_t a : first) {
      const vec x = m.water.template get<field::Position>(a);
      const T n = m.water.template get<field::Porosity>(a);
      for (int k = 1; k <= layers_; ++k) {
        const index_t b = m.water.add(next_id_++, vec(x - T(k) * o_.spacing * o_.normal));
        m.water.template get<field::Porosity>(b) = n;
        m.water.template get<field::Mass>(b) = T(1);  // volume placeholder until the density is known
      }
    }
    // Pressures and densities from the fluid, then masses for the lattice volume.
    pin(m);
    for (index_t b = 0; b < m.water.owned_size(); ++b) {
      if (distance(m.water.template get<field::Position>(b)) >= T(0)) continue;
      m.water.template get<field::Mass>(b) = m.water.template get<field::Density>(b) * vol;
    }
    m.invalidate_lists();
  }

  /// Every evaluation, after the fluid pressures are known and before any handler copies
  /// water into the halo: pin the buffer's pressure and density.
  template <class M>
  void water_halo(M& m) const {
    pin(m);
  }

  /// After the rates: the buffer moves with the first fluid row, so it takes that row's mean
  /// normal acceleration (its own, from a truncated support and pinned fields, means nothing).
  template <class M>
  void after_evaluate(M& m) const {
    const auto& x = m.water.template get<field::Position>();
    T sum = T(0);
    index_t count = 0;
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const T s = distance(x[a]);
      if (s >= T(0) && s < o_.spacing) {
        sum += m.water_acc[a].dot(o_.normal);
        ++count;
      }
    }
    const T acc = count > 0 ? sum / T(count) : T(0);
    for (index_t a = 0; a < m.water.owned_size(); ++a)
      if (distance(x[a]) < T(0)) m.water_acc[a] = acc * o_.normal;
  }

  template <class M>
  void constrain(M& m, T) {
    v_row_ = follow(m);
  }
  template <class M>
  void constrain_predicted(M& m, T) const {
    follow(m);
  }

  /// Tops up and trims the buffer columns (halo cleared).
  template <class M>
  void after_step(M& m, T) {
    if (layers_ == 0) throw std::logic_error("InflowBuffer: fill(m) was not called");
    const auto& x = m.water.template get<field::Position>();
    const auto& mass = m.water.template get<field::Mass>();
    const T deep = -T(layers_) * o_.spacing;
    T removed = T(0);
    const index_t before = m.water.owned_size();
    m.water.remove_if([&](index_t a) {
      const bool out = distance(x[a]) < deep;
      if (out) removed += mass[a];
      return out;
    });
    removed_ += removed;
    // The lowest particle of every column (columns keyed by their lattice position along the plane).
    std::map<std::array<long, Dim - 1>, index_t> lowest;
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const T s = distance(x[a]);
      if (s >= T(0)) continue;
      const auto key = column(x[a]);
      auto it = lowest.find(key);
      if (it == lowest.end()) {
        lowest.emplace(key, a);
      } else if (s < distance(x[it->second])) {
        it->second = a;
      }
    }
    const T vol = std::pow(o_.spacing, Dim);
    std::vector<index_t> sources;
    for (const auto& [key, a] : lowest) sources.push_back(a);
    for (index_t a : sources) {
      T s = distance(m.water.template get<field::Position>(a));
      index_t src = a;
      while (s - o_.spacing >= deep) {
        const vec xa = m.water.template get<field::Position>(src);
        const index_t b = m.water.add(next_id_++, vec(xa - o_.spacing * o_.normal));
        // Fields of the particle above it; pressure and density are pinned at the next
        // evaluation, the mass is that of the lattice volume at the current density.
        m.water.template get<field::Velocity>(b) = m.water.template get<field::Velocity>(src);
        m.water.template get<field::Porosity>(b) = m.water.template get<field::Porosity>(src);
        m.water.template get<field::Density>(b) = m.water.template get<field::Density>(src);
        m.water.template get<field::Pressure>(b) = m.water.template get<field::Pressure>(src);
        m.water.template get<field::Mass>(b) = m.water.template get<field::Density>(src) * vol;
        created_ += m.water.template get<field::Mass>(b);
        src = b;
        s -= o_.spacing;
      }
    }
    if (m.water.owned_size() != before || removed > T(0)) m.invalidate_lists();
  }

 private:
  // Orthonormal tangent basis of the plane (Dim − 1 vectors).
  void basis() {
    if constexpr (Dim == 2) {
      tangent_[0] = vec(-o_.normal[1], o_.normal[0]);
    } else {
      const vec helper = std::abs(o_.normal[0]) < T(0.9) ? vec(vec::UnitX()) : vec(vec::UnitY());
      tangent_[0] = (helper - helper.dot(o_.normal) * o_.normal).normalized();
      tangent_[1] = o_.normal.cross(tangent_[0]);
    }
  }
  [[nodiscard]] std::array<long, Dim - 1> column(const vec& x) const {
    std::array<long, Dim - 1> key{};
    for (int d = 0; d < Dim - 1; ++d) key[d] = std::lround((x - o_.point).dot(tangent_[d]) / o_.spacing);
    return key;
  }

  // Buffer pressure from a first-order moving-least-squares fit of the fluid pressure around
  // the mirror point: p = 2 p_b − p̂(x_m). Falls back to the kernel-weighted mean where the
  // fluid around x_m does not span the space.
  template <class M>
  void pin(M& m) const {
    const auto& x = m.water.template get<field::Position>();
    const auto& p_all = m.water.template get<field::Pressure>();
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const T reach = m.kernel.support_radius();
    const index_t n = m.water.owned_size();
    // Fluid particles close enough to the plane to be near a mirror point, by column.
    const T band = T(layers_ > 0 ? layers_ : 1) * o_.spacing + reach;
    std::map<std::array<long, Dim - 1>, std::vector<index_t>> fluid;
    std::vector<index_t> buffer;
    for (index_t a = 0; a < n; ++a) {
      const T s = distance(x[a]);
      if (s < T(0)) {
        buffer.push_back(a);
      } else if (s < band) {
        fluid[column(x[a])].push_back(a);
      }
    }
    const long cols = long(std::ceil(reach / o_.spacing)) + 1;
    std::vector<T> p_new(buffer.size());
    for (std::size_t k = 0; k < buffer.size(); ++k) {
      const index_t b = buffer[k];
      const vec xm = x[b] - T(2) * distance(x[b]) * o_.normal;
      Eigen::Matrix<T, Dim + 1, Dim + 1> a = Eigen::Matrix<T, Dim + 1, Dim + 1>::Zero();
      Eigen::Matrix<T, Dim + 1, 1> rhs = Eigen::Matrix<T, Dim + 1, 1>::Zero();
      T wsum = T(0), psum = T(0);
      const auto key = column(xm);
      visit_columns(key, cols, fluid, [&](index_t f) {
        const vec d = x[f] - xm;
        const T r = d.norm();
        if (r >= reach) return;
        const T w = m.kernel.value(r) * mass[f] / rho[f];
        Eigen::Matrix<T, Dim + 1, 1> basis_f;
        basis_f[0] = T(1);
        basis_f.template tail<Dim>() = d / reach;
        a.noalias() += w * basis_f * basis_f.transpose();
        rhs.noalias() += w * p_all[f] * basis_f;
        wsum += w;
        psum += w * p_all[f];
      });
      T p_hat = o_.pressure;
      if (wsum > T(0)) {
        p_hat = psum / wsum;
        const Eigen::FullPivLU<Eigen::Matrix<T, Dim + 1, Dim + 1>> lu(a);
        // The basis is scaled by the support radius, so a well-spread neighbourhood has a
        // moment matrix of order wsum in every entry.
        if (lu.rank() == Dim + 1 && std::abs(a.determinant()) > T(1e-6) * std::pow(wsum, Dim + 1)) {
          const Eigen::Matrix<T, Dim + 1, 1> c = lu.solve(rhs);
          p_hat = c[0];
        }
      }
      p_new[k] = T(2) * o_.pressure - p_hat;
    }
    auto& p = m.water.template get<field::Pressure>();
    auto& density = m.water.template get<field::Density>();
    const auto& porosity = m.water.template get<field::Porosity>();
    for (std::size_t k = 0; k < buffer.size(); ++k) {
      const index_t b = buffer[k];
      p[b] = p_new[k];
      density[b] = porosity[b] * m.water_eos.density(p_new[k]);
    }
  }

  template <class Map, class F>
  static void visit_columns(const std::array<long, Dim - 1>& key, long reach, const Map& map, F&& f) {
    if constexpr (Dim == 2) {
      for (long i = -reach; i <= reach; ++i) {
        auto it = map.find({key[0] + i});
        if (it != map.end())
          for (index_t a : it->second) f(a);
      }
    } else {
      for (long i = -reach; i <= reach; ++i)
        for (long j = -reach; j <= reach; ++j) {
          auto it = map.find({key[0] + i, key[1] + j});
          if (it != map.end())
            for (index_t a : it->second) f(a);
        }
    }
  }

  // Buffer particles (behind the plane at the start of the step) take the first fluid row's
  // mean normal velocity. Returns it.
  template <class M>
  T follow(M& m) const {
    auto& v = m.water.template get<field::Velocity>();
    const std::vector<vec>& x0 = m.x0_water;
    const index_t n = std::min<index_t>(m.water.owned_size(), x0.size());
    T sum = T(0);
    index_t count = 0;
    for (index_t a = 0; a < n; ++a) {
      const T s = distance(x0[a]);
      if (s >= T(0) && s < o_.spacing) {
        sum += v[a].dot(o_.normal);
        ++count;
      }
    }
    const T vn = count > 0 ? sum / T(count) : T(0);
    for (index_t a = 0; a < n; ++a)
      if (distance(x0[a]) < T(0)) v[a] = vn * o_.normal;
    return vn;
  }

  Options o_;
  std::array<vec, Dim - 1> tangent_{};
  int layers_ = 0;
  global_id_t next_id_ = 0;
  T created_ = T(0);
  T removed_ = T(0);
  T v_row_ = T(0);
};

}  // namespace sphmix
