// Shared set-up of the boundary tests: materials, particle blocks and small statistics.
#pragma once

#include <sphmix/setup/saturated_box.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace sphmix::test {

// The paper's soil and water (physics.md §2).
constexpr double kLambda = 5583e3, kShear = 8375e3, kRhoS = 2000, kRhoF = 1000, kN0 = 0.33, kG = 9.81;

struct Material {
  double lambda = kLambda;
  double shear = kShear;
  double sound_speed = 97.5;   // c_f [m/s]
  double conductivity = 1e-2;  // k [m/s]
  [[nodiscard]] double p_wave_modulus() const { return lambda + 2 * shear; }
  [[nodiscard]] double poisson() const { return lambda / (2 * (lambda + shear)); }
};

/// A mixture with one lattice block [lo, hi] of soil (and water unless `water` is false), from
/// the library's set-up (setup/saturated_box.hpp); `gravity` in any direction (a tilted plane's).
template <int Dim = 2>
StandardMixture<Dim> make_block(const Material& mat, double dd, Vec<Dim, double> lo, Vec<Dim, double> hi, bool water,
                                Vec<Dim, double> gravity = Vec<Dim, double>::Zero()) {
  const SoilMaterial soil{mat.lambda, mat.shear, kRhoS, kN0, mat.conductivity};
  const BoxLattice<Dim> lattice{lo, hi, dd, 1.2};
  StandardMixture<Dim> m = water ? make_saturated_box<Dim>(soil, WaterMaterial{kRhoF, mat.sound_speed}, lattice)
                                 : make_dry_box<Dim>(soil, lattice);
  m.params.gravity = gravity;
  return m;
}

/// Least-squares slope of y against x.
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// Mass-weighted mean velocity of the owned soil particles.
template <class M>
Vec<M::dim, double> mean_soil_velocity(const M& m) {
  Vec<M::dim, double> p = Vec<M::dim, double>::Zero();
  double mass = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    p += m.soil.template get<field::Mass>(i) * m.soil.template get<field::Velocity>(i);
    mass += m.soil.template get<field::Mass>(i);
  }
  return p / mass;
}

}  // namespace sphmix::test
