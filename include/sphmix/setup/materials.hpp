#pragma once
/// \file
/// The materials of a saturated soil, given once: a linear elastic skeleton with its
/// permeability (SoilMaterial) and Tait pore water (WaterMaterial), with the moduli and wave
/// speeds derived from them, and `validate`, which names the member and the allowed range of
/// a value out of it. The set-up helpers (setup/saturated_box.hpp, setup/servo.hpp) take these;
/// so does the consolidation scenario, whose [soil] and [water] tables are their members.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sphmix {

/// A linear elastic soil skeleton of incompressible grains, and its permeability. Defaults are
/// the paper's soil.
struct SoilMaterial {
  double lambda = 5583e3;         ///< Lamé's λ [Pa], > −2G/3 (Poisson's ratio in (−1, 0.5))
  double shear_modulus = 8375e3;  ///< G = μ [Pa], > 0
  double grain_density = 2000.0;  ///< intrinsic grain density ρ̃_s [kg/m³], > 0
  double porosity = 0.33;         ///< initial porosity n₀, in (0, 1)
  double conductivity = 0.01;     ///< hydraulic conductivity k [m/s], > 0 (Darcy: q = −(k/γ_w)∇p)
  bool operator==(const SoilMaterial&) const = default;

  /// Constrained (oedometric, P-wave) modulus M = λ + 2G [Pa].
  [[nodiscard]] double constrained_modulus() const { return lambda + 2.0 * shear_modulus; }
  /// Poisson's ratio ν = λ/(2(λ + G)).
  [[nodiscard]] double poisson_ratio() const { return lambda / (2.0 * (lambda + shear_modulus)); }
  /// Partial density of the skeleton (1 − n) ρ̃_s [kg/m³].
  [[nodiscard]] double partial_density() const { return (1.0 - porosity) * grain_density; }
};

/// Pore water: Tait's equation of state on the intrinsic density, p = B[(ρ̃/ρ̃₀)⁷ − 1],
/// B = ρ̃₀c_f²/7. Defaults are the paper's water.
struct WaterMaterial {
  double density = 1000.0;    ///< intrinsic reference density ρ̃_f0 [kg/m³], > 0
  double sound_speed = 97.5;  ///< c_f [m/s], > 0
  double viscosity = 1e-3;    ///< dynamic viscosity μ_f [Pa s], >= 0
  bool operator==(const WaterMaterial&) const = default;

  /// Bulk modulus K_f = ρ̃_f0 c_f² [Pa].
  [[nodiscard]] double bulk_modulus() const { return density * sound_speed * sound_speed; }
};

namespace detail::materials {
inline std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
inline void require(bool ok, const char* what, const char* member, double value, const char* range) {
  if (!ok) {
    throw std::invalid_argument(std::string(what) + "::" + member + " = " + number(value) +
                                " is outside the allowed range " + range);
  }
}
}  // namespace detail::materials

/// Throws std::invalid_argument naming the member, its value and the allowed range when one of
/// `s`'s values is out of its range (NaN included).
inline void validate(const SoilMaterial& s) {
  using detail::materials::require;
  require(s.shear_modulus > 0 && std::isfinite(s.shear_modulus), "SoilMaterial", "shear_modulus", s.shear_modulus,
          "(0, inf)");
  // ν ∈ (−1, 0.5) ⇔ λ > −2G/3 (bulk modulus K > 0) for G > 0.
  require(std::isfinite(s.lambda) && s.lambda > -2.0 * s.shear_modulus / 3.0, "SoilMaterial", "lambda", s.lambda,
          "(-2G/3, inf), Poisson's ratio lambda/(2(lambda + G)) in (-1, 0.5)");
  require(s.grain_density > 0 && std::isfinite(s.grain_density), "SoilMaterial", "grain_density", s.grain_density,
          "(0, inf)");
  require(s.porosity > 0 && s.porosity < 1, "SoilMaterial", "porosity", s.porosity, "(0, 1)");
  require(s.conductivity > 0 && std::isfinite(s.conductivity), "SoilMaterial", "conductivity", s.conductivity,
          "(0, inf)");
}

/// As validate(const SoilMaterial&), for the water.
inline void validate(const WaterMaterial& w) {
  using detail::materials::require;
  require(w.density > 0 && std::isfinite(w.density), "WaterMaterial", "density", w.density, "(0, inf)");
  require(w.sound_speed > 0 && std::isfinite(w.sound_speed), "WaterMaterial", "sound_speed", w.sound_speed,
          "(0, inf)");
  require(w.viscosity >= 0 && std::isfinite(w.viscosity), "WaterMaterial", "viscosity", w.viscosity, "[0, inf)");
}

/// Density of the saturated mixture (1 − n) ρ̃_s + n ρ̃_f0 [kg/m³].
inline double mixture_density(const SoilMaterial& s, const WaterMaterial& w) {
  return s.partial_density() + s.porosity * w.density;
}

/// K_f/(n M): how close the constituents are to incompressible (Terzaghi's limit is ∞).
inline double stiffness_ratio(const SoilMaterial& s, const WaterMaterial& w) {
  return w.bulk_modulus() / (s.porosity * s.constrained_modulus());
}

/// Undrained (coupled) P-wave speed c_u = √((M + K_f/n)/ρ_mix) [m/s]: the speed at which a
/// load's front crosses a layer before any water has moved relative to the skeleton.
inline double undrained_wave_speed(const SoilMaterial& s, const WaterMaterial& w) {
  return std::sqrt((s.constrained_modulus() + w.bulk_modulus() / s.porosity) / mixture_density(s, w));
}

}  // namespace sphmix
