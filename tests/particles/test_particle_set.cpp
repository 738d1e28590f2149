// ParticleSet: typed fields, add/remove, reorder keeps every field of a particle together,
// halo copies come after owned particles.
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/particles/concepts.hpp>
#include <sphmix/particles/particle_set.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace sphmix;
using Set2 = ParticleSet<2, double, field::Position, field::Velocity, field::Mass>;

TEST_CASE("fields are typed and zero-initialised", "[particles]") {
  Set2 s;
  const index_t i = s.add(17, Vec<2, double>(1.0, 2.0));
  CHECK(s.size() == 1);
  CHECK(s.get<field::GlobalId>(i) == 17u);
  CHECK(s.get<field::Position>(i) == Vec<2, double>(1.0, 2.0));
  CHECK(s.get<field::Velocity>(i).norm() == 0.0);
  CHECK(s.get<field::Mass>(i) == 0.0);
  static_assert(std::is_same_v<std::remove_cvref_t<decltype(s.get<field::Mass>(0))>, double>);
  static_assert(Set2::has<field::Velocity> && !Set2::has<field::Density>);
}

TEST_CASE("remove_if and permute keep fields together", "[particles]") {
  Set2 s;
  for (global_id_t id = 0; id < 50; ++id) {
    const index_t i = s.add(id, Vec<2, double>(double(id), -double(id)));
    s.get<field::Mass>(i) = 10.0 * double(id);
    s.get<field::Velocity>(i) = Vec<2, double>(0.5 * double(id), 0);
  }
  const index_t removed = s.remove_if([&](index_t i) { return s.get<field::GlobalId>(i) % 3 == 0; });
  CHECK(removed == 17);
  CHECK(s.size() == 33);
  CHECK(s.owned_size() == 33);

  std::vector<index_t> order(s.size());
  for (index_t k = 0; k < s.size(); ++k) order[k] = s.size() - 1 - k;
  s.permute(order);
  for (index_t i = 0; i < s.size(); ++i) {
    const double id = double(s.get<field::GlobalId>(i));
    CHECK(s.get<field::Mass>(i) == 10.0 * id);
    CHECK(s.get<field::Position>(i) == Vec<2, double>(id, -id));
    CHECK(s.get<field::Velocity>(i)[0] == 0.5 * id);
    CHECK(s.get<field::GlobalId>(i) % 3 != 0);
  }
}

TEST_CASE("cell-order reordering is a permutation that groups particles spatially", "[particles]") {
  Set2 s;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (global_id_t id = 0; id < 500; ++id) s.add(id, Vec<2, double>(u(rng), u(rng)));
  CellList<2> cells(1.0);
  cells.build(s.get<field::Position>());
  s.permute(cells.order());
  CHECK(s.size() == 500);
  std::vector<bool> seen(500, false);
  for (index_t i = 0; i < s.size(); ++i) seen[s.get<field::GlobalId>(i)] = true;
  CHECK(std::count(seen.begin(), seen.end(), true) == 500);
  // After sorting, rebuilding gives the identity order.
  cells.build(s.get<field::Position>());
  for (index_t k = 0; k < s.size(); ++k) CHECK(cells.order()[k] == k);
}

TEST_CASE("halo copies follow owned particles", "[particles]") {
  Set2 s;
  s.add(1, Vec<2, double>(0, 0));
  s.add(2, Vec<2, double>(1, 0));
  s.add_halo(99, Vec<2, double>(2, 0));
  CHECK(s.owned_size() == 2);
  CHECK(s.halo_size() == 1);
  CHECK_THROWS_AS(s.add(3, Vec<2, double>(0, 1)), std::logic_error);
  s.clear_halo();
  CHECK(s.size() == 2);
  CHECK(s.halo_size() == 0);
}

TEST_CASE("halo slots filled in place equal halo copies appended one by one", "[particles]") {
  Set2 a;
  for (int k = 0; k < 5; ++k) {
    const index_t i = a.add(global_id_t(10 + k), Vec<2, double>(k, 2.0 * k));
    a.get<field::Velocity>(i) = Vec<2, double>(-k, 0.5 * k);
    a.get<field::Mass>(i) = 1.0 + k;
  }
  Set2 b = a;
  // Appended: images of particles 3, 0, 4 at new positions.
  const index_t src[3] = {3, 0, 4};
  for (int k = 0; k < 3; ++k) a.add_halo_copy(src[k], Vec<2, double>(-1.0 - k, 7.0));
  // Counted first, then written in any order into their slots.
  const index_t first = b.grow_halo(3);
  CHECK(first == b.owned_size());
  CHECK(b.size() == 8);
  for (int k = 2; k >= 0; --k) b.copy_to_halo(first + index_t(k), src[k], Vec<2, double>(-1.0 - k, 7.0));
  REQUIRE(a.size() == b.size());
  for (index_t i = 0; i < a.size(); ++i) {
    CHECK(a.get<field::GlobalId>(i) == b.get<field::GlobalId>(i));
    CHECK(a.get<field::Position>(i) == b.get<field::Position>(i));
    CHECK(a.get<field::Velocity>(i) == b.get<field::Velocity>(i));
    CHECK(a.get<field::Mass>(i) == b.get<field::Mass>(i));
  }
  CHECK(b.get<field::GlobalId>(first) == 13);  // the source's id: a halo copy is the same particle
  b.clear_halo();
  CHECK(b.size() == 5);
}
