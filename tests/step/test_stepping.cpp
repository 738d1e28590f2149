// The stepping policy's set-up: terms defaulted or given in any order, the plates reached by
// index, hooks checked against the shipped handlers and terms, and walls and plates refusing a
// normal that cannot be normalised.
#include <sphmix/step/assemblies.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace sphmix;

namespace {

using M2 = StandardMixture<2>;
using M3 = StandardMixture<3>;

// The hooks every shipped handler and term lists agree with what it defines (compiling is
// passing; a mismatch is a static_assert naming the hook).
static_assert(check_boundary_handler<GhostBox<2>, M2>() && BoundaryHandler<GhostBox<3>, M3>);
static_assert(BoundaryHandler<MirrorWalls<2>, M2> && BoundaryHandler<Plate<3>, M3>);
static_assert(check_force_term<terms::DarcyDrag, M2>() && ForceTerm<terms::WaterViscousStress, M3>);
static_assert(lists(terms::DarcyDrag::hooks, TermHooks::implicit_update));
static_assert(!lists(terms::Gravity::hooks, TermHooks::time_step_limit));

struct NoHooks {
  static constexpr const char* name = "no hooks";
  void accumulate(M2&) const {}
};
static_assert(!ForceTerm<NoHooks, M2> && !TermDeclaration<NoHooks>);
static_assert(IntegratorTag<Midpoint> && !IntegratorTag<int>);
static_assert(BoundaryPack<WallsAndPlates<2>> && !BoundaryPack<GhostBox<2>>);

Plate<2> top_plate() {
  Plate<2>::Options o;
  o.point = Vec<2, double>(0, 10);
  o.normal = Vec<2, double>(0, -2);  // normalised by the plate
  o.porous = true;
  return Plate<2>(o);
}

WallsAndPlates<2> box_with_plate() {
  std::vector<WallPlane<2>> walls = {{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                     {Vec<2, double>(2, 0), Vec<2, double>(-1, 0)},
                                     {Vec<2, double>(0, 0), Vec<2, double>(0, 1)}};
  return WallsAndPlates<2>(GhostBox<2>(walls, {top_plate()}, Slip::free));
}

}  // namespace

TEST_CASE("policy: the paper's assembly from its boundaries alone, every term defaulted", "[step]") {
  PaperMixtureStep<WallsAndPlates<2>> step(box_with_plate());
  CHECK(step.term<terms::DarcyDrag>().integration == terms::DragIntegration::implicit);
  CHECK(step.term<terms::SoilArtificialStress>().epsilon == terms::SoilArtificialStress{}.epsilon);
  // plate(i) reaches the plate inside the ghost box, normalised, and refuses an index past it.
  CHECK(step.plate(0).options().normal.isApprox(Vec<2, double>(0, -1)));
  CHECK(step.plate(0).point() == Vec<2, double>(0, 10));
  CHECK_THROWS_AS(step.plate(1), std::out_of_range);
}

TEST_CASE("policy: terms given in any order replace the defaults, the rest stay default", "[step]") {
  PaperMixtureStep<WallsAndPlates<2>> step(box_with_plate(), terms::SoilArtificialStress::lattice_free(),
                                           terms::DarcyDrag(terms::DragIntegration::explicit_));
  CHECK(step.term<terms::DarcyDrag>().integration == terms::DragIntegration::explicit_);
  CHECK(step.term<terms::SoilArtificialStress>().form == terms::ArtificialStressForm::lattice_free);
  CHECK(step.term<terms::SoilArtificialStress>().epsilon == 1.0);
  CHECK(step.term<terms::WaterArtificialPressure>().epsilon == terms::WaterArtificialPressure{}.epsilon);
}

TEST_CASE("walls and plates refuse a normal that cannot be normalised", "[step][boundary]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<WallPlane<2>> zero = {{Vec<2, double>(0, 0), Vec<2, double>(0, 0)}};
  CHECK_THROWS_AS(MirrorWalls<2>(zero, Slip::free), std::invalid_argument);
  std::vector<WallPlane<2>> not_finite = {{Vec<2, double>(0, 0), Vec<2, double>(nan, 1)}};
  CHECK_THROWS_AS(MirrorWalls<2>(not_finite, Slip::free), std::invalid_argument);
  Plate<3>::Options o;
  o.normal = Vec<3, double>::Zero();
  CHECK_THROWS_AS(Plate<3>(o), std::invalid_argument);
}
