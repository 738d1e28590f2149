#pragma once
/// \file
/// Builders for initial particle layouts: a box of superimposed soil and water particles on a
/// regular lattice (the paper's Fig. 3), cell-centred so that walls sit half a spacing away.

#include <sphmix/physics/fields.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sphmix {

/// Initial state of one saturated box.
template <int Dim, Scalar T = double>
struct SaturatedBox {
  Vec<Dim, T> lo = Vec<Dim, T>::Zero();  ///< lower corner [m]
  Vec<Dim, T> hi = Vec<Dim, T>::Ones();  ///< upper corner [m]
  T spacing = T(0.5);                    ///< Δd [m]
  T porosity = T(0.33);                  ///< n₀ ∈ (0, 1)
  T grain_density = T(2000);             ///< ρ̃_s [kg/m³]
  T water_density = T(1000);             ///< ρ̃_f0 [kg/m³]
  bool soil = true;                      ///< make soil particles
  bool water = true;                     ///< make water particles
};

/// Number of lattice cells along each axis; throws if the box is not a whole number of
/// spacings (within 1e-9 relative).
template <int Dim, class T>
std::array<long, Dim> lattice_counts(const SaturatedBox<Dim, T>& b) {
  std::array<long, Dim> n{};
  for (int d = 0; d < Dim; ++d) {
    const T cells = (b.hi[d] - b.lo[d]) / b.spacing;
    n[d] = std::lround(cells);
    if (n[d] <= 0 || std::abs(cells - T(n[d])) > T(1e-9) * std::max(T(1), cells)) {
      std::ostringstream msg;
      msg << "SaturatedBox: extent " << (b.hi[d] - b.lo[d]) << " m along axis " << d
          << " is not a whole number of spacings of " << b.spacing << " m";
      throw std::invalid_argument(msg.str());
    }
  }
  return n;
}

/// Appends the box's particles to the soil and water sets. Apparent densities
/// ρ_s = (1 − n₀)ρ̃_s and ρ_f = n₀ρ̃_f, masses ρ ΔV, zero velocity, stress and pressure.
/// Global ids continue from `next_id`, which is advanced; a soil particle and the water
/// particle on the same site get consecutive ids.
template <int Dim, class T, class SoilSetT, class WaterSetT>
void fill_saturated_box(const SaturatedBox<Dim, T>& b, SoilSetT& soil, WaterSetT& water, global_id_t& next_id) {
  if (!(b.porosity > T(0) && b.porosity < T(1))) {
    std::ostringstream msg;
    msg << "SaturatedBox: porosity " << b.porosity << " is outside (0, 1)";
    throw std::invalid_argument(msg.str());
  }
  const auto n = lattice_counts(b);
  const T dv = std::pow(b.spacing, Dim);
  long total = 1;
  for (int d = 0; d < Dim; ++d) total *= n[d];
  for (long k = 0; k < total; ++k) {
    Vec<Dim, T> x;
    long rest = k;
    for (int d = 0; d < Dim; ++d) {
      x[d] = b.lo[d] + (T(rest % n[d]) + T(0.5)) * b.spacing;
      rest /= n[d];
    }
    if (b.soil) {
      const index_t i = soil.add(next_id, x);
      soil.template get<field::Density>(i) = (T(1) - b.porosity) * b.grain_density;
      soil.template get<field::Mass>(i) = (T(1) - b.porosity) * b.grain_density * dv;
      soil.template get<field::Porosity>(i) = b.porosity;
    }
    ++next_id;
    if (b.water) {
      const index_t a = water.add(next_id, x);
      water.template get<field::Density>(a) = b.porosity * b.water_density;
      water.template get<field::Mass>(a) = b.porosity * b.water_density * dv;
      water.template get<field::Porosity>(a) = b.porosity;
    }
    ++next_id;
  }
}

}  // namespace sphmix
