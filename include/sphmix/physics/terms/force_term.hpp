#pragma once
/// \file
/// The ForceTerm concept and the optional hooks a term may have, all listed here.
///
/// A term is a value type with `accumulate(m)` (add its rates to m) and a `name`. It names the
/// optional hooks it has in `static constexpr TermHooks hooks`, and the stepping policy calls
/// exactly those; check_force_term (called by SteppingPolicyWith::evaluate) makes a listed hook
/// the term does not have with the signature below (misspelt, or with other parameters) a
/// compile error naming the hook, and a hook it has but does not list as well.

#include <sphmix/core/types.hpp>

#include <concepts>
#include <vector>

namespace sphmix {

/// The optional hooks of a term, as bits of its `hooks` list.
enum class TermHooks : unsigned {
  none = 0,
  /// `time_step_limit(m)` (const): the term's stable time step [s]; the policy takes half of it.
  time_step_limit = 1u << 0,
  /// `on_reorder(m, soil_new_index, water_new_index)`: follow a spatial sort of the owned
  /// particles (new_index[old]), for a term that keeps particle indices.
  on_reorder = 1u << 1,
  /// `implicit_update(m, dt, vs, vw)` (const): correct the velocities vs, vw implicitly over dt
  /// after each kick (the Darcy drag).
  implicit_update = 1u << 2,
};

constexpr TermHooks operator|(TermHooks a, TermHooks b) { return TermHooks(unsigned(a) | unsigned(b)); }

/// Whether the list `set` contains `hook`.
constexpr bool lists(TermHooks set, TermHooks hook) { return (unsigned(set) & unsigned(hook)) != 0u; }

namespace detail {

template <class Term, class M>
concept HasTermTimeStepLimit = requires(const Term& t, const M& m) {
  { t.time_step_limit(m) } -> std::convertible_to<double>;
};
template <class Term, class M>
concept HasTermOnReorder = requires(Term& t, const M& m, const std::vector<index_t>& order) {
  t.on_reorder(m, order, order);
};
template <class Term, class M>
concept HasImplicitUpdate = requires(const Term& t, M& m, typename M::scalar_type dt,
                                     std::vector<typename M::vec>& v) { t.implicit_update(m, dt, v, v); };

template <class Term, class M>
constexpr bool term_hooks_consistent() {
  constexpr TermHooks s = Term::hooks;
  return lists(s, TermHooks::time_step_limit) == HasTermTimeStepLimit<Term, M> &&
         lists(s, TermHooks::on_reorder) == HasTermOnReorder<Term, M> &&
         lists(s, TermHooks::implicit_update) == HasImplicitUpdate<Term, M>;
}

}  // namespace detail

/// What a force or rate term must provide to take part in a stepping policy over M.
template <class Term, class M>
concept ForceTerm = requires(const Term& t, M& m) {
  { t.accumulate(m) };
  { Term::name } -> std::convertible_to<const char*>;
  { Term::hooks } -> std::convertible_to<TermHooks>;
} && detail::term_hooks_consistent<Term, M>();

/// The same check, one readable message per way of failing it (the policy calls this).
template <class Term, class M>
constexpr bool check_force_term() {
  static_assert(requires { Term::name; }, "ForceTerm: the term must define 'static constexpr const char* name'");
  static_assert(requires(const Term& t, M& m) { t.accumulate(m); },
                "ForceTerm: the term must have a const accumulate(m) that adds its rates to the mixture");
  static_assert(requires { Term::hooks; },
                "ForceTerm: the term must list its optional hooks: 'static constexpr TermHooks hooks = "
                "TermHooks::none' (or TermHooks::time_step_limit | ...; physics/terms/force_term.hpp)");
  if constexpr (requires { Term::hooks; }) {
    constexpr TermHooks s = Term::hooks;
    static_assert(!lists(s, TermHooks::time_step_limit) || detail::HasTermTimeStepLimit<Term, M>,
                  "ForceTerm: 'time_step_limit' is listed in hooks but the term has no const time_step_limit(m) "
                  "returning a time step");
    static_assert(lists(s, TermHooks::time_step_limit) || !detail::HasTermTimeStepLimit<Term, M>,
                  "ForceTerm: the term has time_step_limit(m) but does not list TermHooks::time_step_limit");
    static_assert(!lists(s, TermHooks::on_reorder) || detail::HasTermOnReorder<Term, M>,
                  "ForceTerm: 'on_reorder' is listed in hooks but the term has no "
                  "on_reorder(m, soil_new_index, water_new_index)");
    static_assert(lists(s, TermHooks::on_reorder) || !detail::HasTermOnReorder<Term, M>,
                  "ForceTerm: the term has on_reorder(m, soil_new_index, water_new_index) but does not list "
                  "TermHooks::on_reorder");
    static_assert(!lists(s, TermHooks::implicit_update) || detail::HasImplicitUpdate<Term, M>,
                  "ForceTerm: 'implicit_update' is listed in hooks but the term has no const "
                  "implicit_update(m, dt, soil_velocities, water_velocities)");
    static_assert(lists(s, TermHooks::implicit_update) || !detail::HasImplicitUpdate<Term, M>,
                  "ForceTerm: the term has implicit_update(m, dt, vs, vw) but does not list "
                  "TermHooks::implicit_update");
  }
  return true;
}

}  // namespace sphmix
