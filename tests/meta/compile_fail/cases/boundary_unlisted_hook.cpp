// A hook a handler defines but does not list is an error too: the policy would never call it.
// EXPECT-ERROR: BoundaryHandler: the handler has after_step(m, dt) but does not list BoundaryHooks::after_step
#include <sphmix/boundary/concepts.hpp>

struct Mixture {
  using scalar_type = double;
};

struct Outlet {
  static constexpr const char* name = "outlet";
#ifdef SPHMIX_META_CONTROL
  static constexpr sphmix::BoundaryHooks hooks = sphmix::BoundaryHooks::water_halo | sphmix::BoundaryHooks::after_step;
#else
  static constexpr sphmix::BoundaryHooks hooks = sphmix::BoundaryHooks::water_halo;
#endif
  void water_halo(Mixture&) const {}
  void after_step(Mixture&, double) {}
};

static_assert(sphmix::check_boundary_handler<Outlet, Mixture>());
static_assert(sphmix::BoundaryHandler<Outlet, Mixture>);
