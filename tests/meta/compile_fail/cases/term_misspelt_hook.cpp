// A term's listed hook that is misspelt where it is defined is an error naming the hook (a
// stability limit the policy silently ignored would let the run blow up).
// EXPECT-ERROR: ForceTerm: 'time_step_limit' is listed in hooks but the term has no const time_step_limit(m)
#include <sphmix/physics/terms/force_term.hpp>

struct Mixture {
  using scalar_type = double;
  using vec = sphmix::Vec<2, double>;
};

struct Viscosity {
  static constexpr const char* name = "viscosity";
  static constexpr sphmix::TermHooks hooks = sphmix::TermHooks::time_step_limit;
  void accumulate(Mixture&) const {}
#ifdef SPHMIX_META_CONTROL
  [[nodiscard]] double time_step_limit(const Mixture&) const { return 1e-3; }
#else
  [[nodiscard]] double time_step_limt(const Mixture&) const { return 1e-3; }
#endif
};

static_assert(sphmix::check_force_term<Viscosity, Mixture>());
static_assert(sphmix::ForceTerm<Viscosity, Mixture>);
