// check_neighbour_search names the missing member in one sentence.
// EXPECT-ERROR: NeighbourSearch: the type must define 'radius()', the search radius
#include <sphmix/neighbour/concepts.hpp>

struct SearchWithoutRadius {
  static constexpr int dim = 3;
  using scalar_type = double;
#ifdef SPHMIX_META_CONTROL
  [[nodiscard]] double radius() const { return 1.0; }
#endif
  [[nodiscard]] sphmix::index_t size() const { return 0; }
  template <class F>
  void for_each_neighbour(const sphmix::Vec<3, double>& /*x*/, F&& /*f*/) const {}
};

static_assert(sphmix::check_neighbour_search<SearchWithoutRadius>());
