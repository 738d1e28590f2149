#pragma once
/// \file
/// The BoundaryHandler concept and the hooks a handler may have, all listed here.
///
/// A handler is a value type that takes part in a stepping policy through hooks. It names the
/// ones it has in `static constexpr BoundaryHooks hooks`, and the policy calls exactly those.
/// The list is checked against the members where the handler plugs in
/// (check_boundary_handler, called by SteppingPolicyWith::evaluate): a listed hook the handler
/// does not have with the signature below (misspelt, or with other parameters) is a compile
/// error naming the hook, and so is a hook it has but does not list, which would otherwise
/// never be called.

#include <sphmix/core/types.hpp>

#include <concepts>
#include <type_traits>
#include <vector>

namespace sphmix {

/// The hooks of a boundary handler, as bits of its `hooks` list.
enum class BoundaryHooks : unsigned {
  none = 0,
  /// `soil_halo(m)`, `water_halo(m)`: append ghost or image particles as halo copies (called
  /// every evaluation, after the owned fields they copy are up to date).
  soil_halo = 1u << 0,
  water_halo = 1u << 1,
  /// `after_evaluate(m)`: measure what the halo exerts (plate stress), with halo and cells live.
  after_evaluate = 1u << 2,
  /// `contact(m, dt)`: contact constraints on the owned velocities after the kick's explicit
  /// part, before its implicit corrections (the drag), with the state at the start of the step
  /// in m.x0_soil, m.v0_soil, m.x0_water, m.v0_water. A particle a contact sets the velocity of
  /// is marked in m.soil_pinned / m.water_pinned: the implicit corrections then hold it, and
  /// leave the momentum they would have given it in m.*_pinned_impulse for the contact to take
  /// up (in after_step).
  contact = 1u << 8,
  /// `constrain(m, dt)`: kinematic constraints on the owned velocities after the kick and its
  /// implicit corrections (an inflow buffer following its first row), with the same state.
  constrain = 1u << 3,
  /// `constrain_predicted(m, span)` (const): the same correction, unrecorded, on velocities an
  /// integrator predicts inside a step before it evaluates rates from them.
  constrain_predicted = 1u << 4,
  /// `after_step(m, dt)`: move rigid bodies, remove outflowing particles, record histories.
  after_step = 1u << 5,
  /// `time_step_limit(m)` (const): a stable time step the handler needs [s].
  time_step_limit = 1u << 6,
  /// `on_reorder(m, soil_new_index, water_new_index)`: follow a spatial sort of the owned
  /// particles (new_index[old]), for a handler that keeps particle indices.
  on_reorder = 1u << 7,
};

constexpr BoundaryHooks operator|(BoundaryHooks a, BoundaryHooks b) {
  return BoundaryHooks(unsigned(a) | unsigned(b));
}

/// Whether the list `set` contains `hook`.
constexpr bool lists(BoundaryHooks set, BoundaryHooks hook) { return (unsigned(set) & unsigned(hook)) != 0u; }

namespace detail {

template <class H, class M>
concept HasSoilHalo = requires(H& h, M& m) { h.soil_halo(m); };
template <class H, class M>
concept HasWaterHalo = requires(H& h, M& m) { h.water_halo(m); };
template <class H, class M>
concept HasAfterEvaluate = requires(H& h, M& m) { h.after_evaluate(m); };
template <class H, class M>
concept HasContact = requires(H& h, M& m, typename M::scalar_type dt) { h.contact(m, dt); };
template <class H, class M>
concept HasConstrain = requires(H& h, M& m, typename M::scalar_type dt) { h.constrain(m, dt); };
template <class H, class M>
concept HasConstrainPredicted =
    requires(const H& h, M& m, typename M::scalar_type span) { h.constrain_predicted(m, span); };
template <class H, class M>
concept HasAfterStep = requires(H& h, M& m, typename M::scalar_type dt) { h.after_step(m, dt); };
template <class H, class M>
concept HasHandlerTimeStepLimit = requires(const H& h, const M& m) {
  { h.time_step_limit(m) } -> std::convertible_to<double>;
};
template <class H, class M>
concept HasHandlerOnReorder = requires(H& h, const M& m, const std::vector<index_t>& order) {
  h.on_reorder(m, order, order);
};

template <class H>
concept ListsBoundaryHooks = requires {
  { H::name } -> std::convertible_to<const char*>;
  { H::hooks } -> std::convertible_to<BoundaryHooks>;
};

// Each hook listed exactly if the handler has it.
template <class H, class M>
constexpr bool boundary_hooks_consistent() {
  constexpr BoundaryHooks s = H::hooks;
  return lists(s, BoundaryHooks::soil_halo) == HasSoilHalo<H, M> &&
         lists(s, BoundaryHooks::water_halo) == HasWaterHalo<H, M> &&
         lists(s, BoundaryHooks::after_evaluate) == HasAfterEvaluate<H, M> &&
         lists(s, BoundaryHooks::contact) == HasContact<H, M> &&
         lists(s, BoundaryHooks::constrain) == HasConstrain<H, M> &&
         lists(s, BoundaryHooks::constrain_predicted) == HasConstrainPredicted<H, M> &&
         lists(s, BoundaryHooks::after_step) == HasAfterStep<H, M> &&
         lists(s, BoundaryHooks::time_step_limit) == HasHandlerTimeStepLimit<H, M> &&
         lists(s, BoundaryHooks::on_reorder) == HasHandlerOnReorder<H, M>;
}

}  // namespace detail

/// A boundary handler over mixtures M: a `name`, a `hooks` list, and exactly the listed hooks.
template <class H, class M>
concept BoundaryHandler = detail::ListsBoundaryHooks<H> && detail::boundary_hooks_consistent<H, M>();

/// The same check, one readable message per way of failing it (the policy calls this).
template <class H, class M>
constexpr bool check_boundary_handler() {
  static_assert(requires { H::name; }, "BoundaryHandler: the handler must define 'static constexpr const char* name'");
  static_assert(requires { H::hooks; },
                "BoundaryHandler: the handler must list its hooks: 'static constexpr BoundaryHooks hooks = "
                "BoundaryHooks::constrain | ...' (BoundaryHooks::none if it has none; boundary/concepts.hpp)");
  if constexpr (detail::ListsBoundaryHooks<H>) {
    constexpr BoundaryHooks s = H::hooks;
    using D = std::remove_cvref_t<H>;
    static_assert(!lists(s, BoundaryHooks::soil_halo) || detail::HasSoilHalo<D, M>,
                  "BoundaryHandler: 'soil_halo' is listed in hooks but the handler has no soil_halo(m)");
    static_assert(lists(s, BoundaryHooks::soil_halo) || !detail::HasSoilHalo<D, M>,
                  "BoundaryHandler: the handler has soil_halo(m) but does not list BoundaryHooks::soil_halo");
    static_assert(!lists(s, BoundaryHooks::water_halo) || detail::HasWaterHalo<D, M>,
                  "BoundaryHandler: 'water_halo' is listed in hooks but the handler has no water_halo(m)");
    static_assert(lists(s, BoundaryHooks::water_halo) || !detail::HasWaterHalo<D, M>,
                  "BoundaryHandler: the handler has water_halo(m) but does not list BoundaryHooks::water_halo");
    static_assert(!lists(s, BoundaryHooks::after_evaluate) || detail::HasAfterEvaluate<D, M>,
                  "BoundaryHandler: 'after_evaluate' is listed in hooks but the handler has no after_evaluate(m)");
    static_assert(lists(s, BoundaryHooks::after_evaluate) || !detail::HasAfterEvaluate<D, M>,
                  "BoundaryHandler: the handler has after_evaluate(m) but does not list BoundaryHooks::after_evaluate");
    static_assert(!lists(s, BoundaryHooks::contact) || detail::HasContact<D, M>,
                  "BoundaryHandler: 'contact' is listed in hooks but the handler has no contact(m, dt)");
    static_assert(lists(s, BoundaryHooks::contact) || !detail::HasContact<D, M>,
                  "BoundaryHandler: the handler has contact(m, dt) but does not list BoundaryHooks::contact");
    static_assert(!lists(s, BoundaryHooks::constrain) || detail::HasConstrain<D, M>,
                  "BoundaryHandler: 'constrain' is listed in hooks but the handler has no constrain(m, dt)");
    static_assert(lists(s, BoundaryHooks::constrain) || !detail::HasConstrain<D, M>,
                  "BoundaryHandler: the handler has constrain(m, dt) but does not list BoundaryHooks::constrain");
    static_assert(!lists(s, BoundaryHooks::constrain_predicted) || detail::HasConstrainPredicted<D, M>,
                  "BoundaryHandler: 'constrain_predicted' is listed in hooks but the handler has no const "
                  "constrain_predicted(m, span)");
    static_assert(lists(s, BoundaryHooks::constrain_predicted) || !detail::HasConstrainPredicted<D, M>,
                  "BoundaryHandler: the handler has constrain_predicted(m, span) but does not list "
                  "BoundaryHooks::constrain_predicted");
    static_assert(!lists(s, BoundaryHooks::after_step) || detail::HasAfterStep<D, M>,
                  "BoundaryHandler: 'after_step' is listed in hooks but the handler has no after_step(m, dt)");
    static_assert(lists(s, BoundaryHooks::after_step) || !detail::HasAfterStep<D, M>,
                  "BoundaryHandler: the handler has after_step(m, dt) but does not list BoundaryHooks::after_step");
    static_assert(!lists(s, BoundaryHooks::time_step_limit) || detail::HasHandlerTimeStepLimit<D, M>,
                  "BoundaryHandler: 'time_step_limit' is listed in hooks but the handler has no const "
                  "time_step_limit(m) returning a time step");
    static_assert(lists(s, BoundaryHooks::time_step_limit) || !detail::HasHandlerTimeStepLimit<D, M>,
                  "BoundaryHandler: the handler has time_step_limit(m) but does not list "
                  "BoundaryHooks::time_step_limit");
    static_assert(!lists(s, BoundaryHooks::on_reorder) || detail::HasHandlerOnReorder<D, M>,
                  "BoundaryHandler: 'on_reorder' is listed in hooks but the handler has no "
                  "on_reorder(m, soil_new_index, water_new_index)");
    static_assert(lists(s, BoundaryHooks::on_reorder) || !detail::HasHandlerOnReorder<D, M>,
                  "BoundaryHandler: the handler has on_reorder(m, soil_new_index, water_new_index) but does not "
                  "list BoundaryHooks::on_reorder");
  }
  return true;
}

}  // namespace sphmix
