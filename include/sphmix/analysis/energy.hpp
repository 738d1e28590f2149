#pragma once
/// \file
/// The mechanical energy held by a mixture's owned particles, per unit thickness in 2-D:
/// kinetic (both phases), elastic (the skeleton's, from its effective stress), the pore
/// water's compression, and the potential of gravity. With the work done on the mixture
/// through its boundaries, it gives an energy balance that a run can watch: drag, artificial
/// viscosity and the water that leaves only remove energy, so stored energy growing beyond the
/// work done on the mixture means the scheme itself is feeding it (step/watch.hpp).
#include <sphmix/physics/fields.hpp>
#include <sphmix/physics/materials.hpp>

#include <cstddef>

namespace sphmix {

/// Energies [J, or J/m in 2-D] of a mixture state; total() is their sum.
struct MixtureEnergy {
  double kinetic = 0;      ///< Σ ½ m |v|², soil and water
  double elastic = 0;      ///< Σ V_s w(σ′), w the complementary energy density of the soil law
  double compression = 0;  ///< Σ (water's intrinsic volume) p²/(2K_f)
  double potential = 0;    ///< Σ m (−g·x), both phases
  [[nodiscard]] double total() const { return kinetic + elastic + compression + potential; }
};

/// The elastic energy density of an effective stress for an isotropic law with shear modulus G
/// and bulk modulus K: w = s:s/(4G) + p′²/(2K), s the deviator and p′ the mean stress of the
/// 3 × 3 σ′ (σ′_zz included in plane strain). Laws without these moduli count no elastic energy.
template <class Law, class T>
double elastic_energy_density(const Law& law, const Mat3<T>& stress) {
  if constexpr (requires { law.shear_modulus(); law.bulk_modulus(); }) {
    const double mean = double(stress.trace()) / 3.0;
    const Mat3<T> dev = stress - T(mean) * Mat3<T>::Identity();
    return double(dev.squaredNorm()) / (4.0 * double(law.shear_modulus())) +
           mean * mean / (2.0 * double(law.bulk_modulus()));
  } else {
    return 0.0;
  }
}

/// The energies of mixture `m`'s owned particles (a serial pass: call it at output intervals,
/// not in every step of a large run).
template <class M>
MixtureEnergy mixture_energy(const M& m) {
  MixtureEnergy e;
  const auto& g = m.params.gravity;
  const auto& xs = m.soil.template get<field::Position>();
  const auto& vs = m.soil.template get<field::Velocity>();
  const auto& ms = m.soil.template get<field::Mass>();
  const auto& rs = m.soil.template get<field::Density>();
  const auto& ss = m.soil.template get<field::EffectiveStress>();
  for (std::size_t i = 0; i < m.soil.owned_size(); ++i) {
    e.kinetic += 0.5 * double(ms[i]) * double(vs[i].squaredNorm());
    e.potential -= double(ms[i]) * double(g.dot(xs[i]));
    e.elastic += double(ms[i] / rs[i]) * elastic_energy_density(m.soil_law, ss[i]);
  }
  const auto& xw = m.water.template get<field::Position>();
  const auto& vw = m.water.template get<field::Velocity>();
  const auto& mw = m.water.template get<field::Mass>();
  const auto& rw = m.water.template get<field::Density>();
  const auto& nw = m.water.template get<field::Porosity>();
  const auto& pw = m.water.template get<field::Pressure>();
  const double kf = double(m.water_eos.bulk_modulus());
  for (std::size_t a = 0; a < m.water.owned_size(); ++a) {
    e.kinetic += 0.5 * double(mw[a]) * double(vw[a].squaredNorm());
    e.potential -= double(mw[a]) * double(g.dot(xw[a]));
    // The water's own volume is m/ρ̃ = n m/ρ_f (ρ_f the apparent density).
    e.compression += double(nw[a] * mw[a] / rw[a]) * double(pw[a]) * double(pw[a]) / (2.0 * kf);
  }
  return e;
}

}  // namespace sphmix
