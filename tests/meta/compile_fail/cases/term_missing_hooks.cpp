// A term must list its optional hooks (TermHooks::none if it has none); the error says how.
// EXPECT-ERROR: ForceTerm: the term must list its optional hooks
#include <sphmix/physics/terms/force_term.hpp>

struct Mixture {
  using scalar_type = double;
  using vec = sphmix::Vec<2, double>;
};

struct Buoyancy {
  static constexpr const char* name = "buoyancy";
#ifdef SPHMIX_META_CONTROL
  static constexpr sphmix::TermHooks hooks = sphmix::TermHooks::none;
#endif
  void accumulate(Mixture&) const {}
};

static_assert(sphmix::check_force_term<Buoyancy, Mixture>());
static_assert(sphmix::ForceTerm<Buoyancy, Mixture>);
