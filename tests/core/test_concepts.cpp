// Compile-time checks: shipped types model their concepts, wrong types do not. Compiling is
// passing; the runtime case only records that the static checks were built.
#include <sphmix/sphmix.hpp>

#include <catch2/catch.hpp>

using namespace sphmix;

static_assert(SmoothingKernel<WendlandC2<2>> && SmoothingKernel<WendlandC2<3, float>>);
static_assert(SmoothingKernel<CubicSpline<2>> && SmoothingKernel<CubicSpline<3>>);
static_assert(check_smoothing_kernel<WendlandC2<2>>());
static_assert(!SmoothingKernel<int>);
static_assert(!SmoothingKernel<CellList<2>>);

static_assert(NeighbourSearch<CellList<2>> && NeighbourSearch<CellList<3, float>>);
static_assert(NeighbourSearch<BruteForceSearch<3>>);
static_assert(check_neighbour_search<CellList<3>>());
static_assert(!NeighbourSearch<WendlandC2<2>>);

using Soil2 = ParticleSet<2, double, field::Position, field::Velocity, field::Mass, field::Density>;
static_assert(ParticleContainer<Soil2>);
static_assert(check_particle_container<Soil2>());
static_assert(ParticleSetWith<Soil2, field::Mass, field::Density>);
static_assert(!ParticleSetWith<Soil2, field::Acceleration>);
static_assert(!ParticleContainer<std::vector<double>>);
static_assert(FieldTag<field::Velocity> && !FieldTag<int>);

namespace {
struct KernelWithoutSupport {
  static constexpr int dim = 2;
  using scalar_type = double;
  double h() const { return 1; }
  double value(double) const { return 0; }
  double dW_dr(double) const { return 0; }
  Vec<2, double> gradient(const Vec<2, double>&, double) const { return Vec<2, double>::Zero(); }
};
}  // namespace
static_assert(!SmoothingKernel<KernelWithoutSupport>);

TEST_CASE("concept checks compiled", "[concepts]") { SUCCEED("static assertions hold"); }
