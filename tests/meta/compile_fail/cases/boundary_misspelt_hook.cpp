// A hook listed in a handler's hooks but misspelt where it is defined is an error naming the
// hook (without the list it would be skipped silently: the policy calls only listed hooks).
// EXPECT-ERROR: BoundaryHandler: 'constrain' is listed in hooks but the handler has no constrain(m, dt)
#include <sphmix/boundary/concepts.hpp>

struct Mixture {
  using scalar_type = double;
};

struct Wall {
  static constexpr const char* name = "wall";
  static constexpr sphmix::BoundaryHooks hooks = sphmix::BoundaryHooks::constrain;
#ifdef SPHMIX_META_CONTROL
  void constrain(Mixture&, double) {}
#else
  void constrian(Mixture&, double) {}
#endif
};

static_assert(sphmix::check_boundary_handler<Wall, Mixture>());
static_assert(sphmix::BoundaryHandler<Wall, Mixture>);
