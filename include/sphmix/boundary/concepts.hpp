#pragma once
/// \file
/// The BoundaryHandler concept. A handler is a value type that takes part in a stepping policy
/// through any of these hooks (each optional, detected at compile time):
///  - `soil_halo(m)`, `water_halo(m)`: append ghost or image particles as halo copies (called
///    every evaluation, after the owned fields it copies are up to date);
///  - `after_evaluate(m)`: measure what the halo exerts (plate stress), with halo and cells live;
///  - `constrain(m, dt)`: correct owned velocities after the kick (contact), with the state at
///    the start of the step in m.x0_soil, m.v0_soil, m.x0_water, m.v0_water;
///  - `constrain_predicted(m, span)`: the same correction, unrecorded, on the velocities an
///    integrator predicts inside a step before it evaluates rates from them;
///  - `after_step(m, dt)`: move rigid bodies, remove outflowing particles, record histories;
///  - `time_step_limit(m)`.
/// Every handler has a `name`.

#include <concepts>

namespace sphmix {

template <class H, class M>
concept BoundaryHandler =
    requires {
      { H::name } -> std::convertible_to<const char*>;
    } &&
    (
        requires(H& h, M& m) { h.soil_halo(m); } || requires(H& h, M& m) { h.water_halo(m); } ||
        requires(H& h, M& m, typename M::scalar_type dt) { h.constrain(m, dt); } ||
        requires(H& h, M& m, typename M::scalar_type dt) { h.after_step(m, dt); });

}  // namespace sphmix
