// Shared set-up of the boundary tests: materials, particle blocks and small statistics.
#pragma once

#include <sphmix/kernel/wendland.hpp>
#include <sphmix/setup/lattice.hpp>
#include <sphmix/step/assemblies.hpp>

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

/// A mixture with one lattice block [lo, hi] of soil (and water unless `water` is false).
template <int Dim = 2>
StandardMixture<Dim> make_block(const Material& mat, double dd, Vec<Dim, double> lo, Vec<Dim, double> hi, bool water,
                                Vec<Dim, double> gravity = Vec<Dim, double>::Zero()) {
  MixtureParameters<Dim> p;
  p.spacing = dd;
  p.conductivity = mat.conductivity;
  p.soil_grain_density = kRhoS;
  p.gravity_for_darcy = kG;
  p.gravity = gravity;
  StandardMixture<Dim> m(WendlandC2<Dim>(1.2 * dd), LinearElastic<>::from_lame(mat.lambda, mat.shear),
                         TaitWater<>(kRhoF, mat.sound_speed), p);
  SaturatedBox<Dim> b;
  b.lo = lo;
  b.hi = hi;
  b.spacing = dd;
  b.porosity = kN0;
  b.grain_density = kRhoS;
  b.water_density = kRhoF;
  b.water = water;
  global_id_t id = 0;
  fill_saturated_box(b, m.soil, m.water, id);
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
