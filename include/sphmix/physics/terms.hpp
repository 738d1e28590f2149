#pragma once
/// \file
/// Force and rate terms of the two-phase mixture (the paper's section 3), one policy each;
/// this header includes them all (physics/terms/*.hpp, one file per group).
///
/// A term is a value type with `accumulate(m)`, adding its share to the rate arrays of a
/// Mixture `m` (gather loops over owned particles, halo particles as neighbours). A term may
/// also provide `time_step_limit(m)` (the largest stable Δt it allows) and
/// `implicit_update(m, dt, v_soil, v_water)` (a velocity correction applied after the explicit
/// kick to the owned particles' entries of v_soil and v_water, used by the implicit drag).
/// Sign convention: σ′ tension positive, p compression positive. i, j: soil; a, b: water;
/// V = m/ρ.
///
/// Every soil–water interaction is evaluated pairwise with the same expression from both
/// sides (x_ia = −x_ai exactly, so ∇_i W_ia = −∇_a W_ai bit for bit), so the pair exerts equal
/// and opposite forces and the total momentum is conserved to round-off.
///
///   terms/force_term.hpp            the ForceTerm concept
///   terms/mass.hpp                  MassAndPorosity, DensityDiffusion (δ-SPH)
///   terms/soil.hpp                  EffectiveStressRate, EffectiveStressDivergence, SoilArtificialStress
///   terms/artificial_viscosity.hpp  ArtificialViscosity, SoilArtificialViscosity, WaterArtificialViscosity
///   terms/water.hpp                 WaterPressureGradient, WaterArtificialPressure, WaterViscousStress
///   terms/interphase.hpp            PorePressureCoupling (includes darcy_drag.hpp)
///   terms/darcy_drag.hpp            DarcyDrag
///   terms/gravity.hpp               Gravity
///   terms/damping.hpp               Damping (dynamic relaxation)
///   terms/hourglass.hpp             SoilHourglassControl (zero-energy modes of the skeleton)

#include <sphmix/physics/terms/artificial_viscosity.hpp>
#include <sphmix/physics/terms/damping.hpp>
#include <sphmix/physics/terms/force_term.hpp>
#include <sphmix/physics/terms/gravity.hpp>
#include <sphmix/physics/terms/hourglass.hpp>
#include <sphmix/physics/terms/interphase.hpp>
#include <sphmix/physics/terms/mass.hpp>
#include <sphmix/physics/terms/soil.hpp>
#include <sphmix/physics/terms/water.hpp>
