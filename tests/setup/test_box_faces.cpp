// Boundaries given face by face (setup/box_faces.hpp): what each face builds, the errors that
// name the face, and two dry elastic blocks loaded by a plate on top, settled by dynamic
// relaxation and compared with their exact static solutions:
//  - confined (oedometer): free-slip walls on the sides and the base; σ_zz = −σ, the lateral
//    stress K₀σ with K₀ = λ/(λ + 2G), and the plate settling σH/M, M = λ + 2G (the ghosts
//    continue the skeleton to the planes, so the body between base and plate is H long);
//  - unconfined: the sides free surfaces; σ_zz = −σ and no lateral stress (uniaxial stress
//    in plane strain).
#include <sphmix/setup/box_faces.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/assemblies.hpp>
#include <sphmix/step/run.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

using namespace sphmix;

namespace {

using Box2 = BoxLattice<2>;
using FaceStep = DrySoilStep<Boundaries<PhaseGhostBox<2>>>;

// The message of the std::invalid_argument `f` throws ("" if none).
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

struct Loaded {
  double szz = 0, sxx = 0;  // mean interior σ_zz and σ_xx (at least a spacing from the sides)
  double sxx_worst = 0;     // largest |σ_xx| over every particle
  double settlement = 0;    // the plate's displacement
};

// A 2 m × 2 m dry block at Δd = 0.2 m, sides as given, a free-slip base, under σ on top.
Loaded load_block(const FaceSpec& sides, double sigma) {
  const SoilMaterial soil;
  const double w = 2.0, h = 2.0, dd = 0.2;
  const Box2 box{Vec<2, double>::Zero(), Vec<2, double>(w, h), dd};
  auto m = make_dry_box<2>(soil, box, 0.0);
  BoxFaces<2> faces;
  faces.lower(0) = sides;
  faces.upper(0) = sides;
  // The servo's gain is matched to the step the run takes, which the step knows.
  const double dt = FaceStep(Boundaries<PhaseGhostBox<2>>(make_box_boundaries<2>(faces, box, soil))).time_step(m).dt;
  faces.upper(1) = face::plate(sigma, false);
  FaceStep step(Boundaries<PhaseGhostBox<2>>(make_box_boundaries<2>(faces, box, soil, dt)));
  const double c_p = std::sqrt(soil.constrained_modulus() / soil.partial_density());
  const double omega = 0.5 * std::numbers::pi * c_p / h;  // the column's fundamental mode
  step.term<terms::Damping>().soil = 2 * omega;           // critical damping
  RunOptions<2> checks;
  checks.lo = Vec<2, double>::Zero();
  checks.hi = Vec<2, double>(w, h);
  checks.margin = w;
  (void)run(step, m, 60 / omega, NoObserver{}, checks);

  Loaded out;
  long n = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const Vec<2, double> x = m.soil.get<field::Position>(i);
    const Mat3<double>& s = m.soil.get<field::EffectiveStress>(i);
    out.sxx_worst = std::max(out.sxx_worst, std::abs(s(0, 0)));
    if (x[0] < dd || x[0] > w - dd) continue;
    out.szz += s(1, 1);
    out.sxx += s(0, 0);
    ++n;
  }
  out.szz /= double(n);
  out.sxx /= double(n);
  out.settlement = step.plate(0).displacement();  // along its inward normal
  return out;
}

}  // namespace

TEST_CASE("box faces: each face becomes the plane, plate or surface it names", "[setup][faces]") {
  const SoilMaterial soil;
  const WaterMaterial water;
  const Box2 box{Vec<2, double>(1, 2), Vec<2, double>(5, 4), 0.25};
  BoxFaces<2> faces;
  faces.sides_and_base(face::wall(true));
  faces.upper(1) = face::plate(12e3);
  const double dt = 1e-3;
  auto b = make_box_boundaries<2>(faces, box, soil, water, dt);
  REQUIRE(b.plates().size() == 1);
  const auto& o = b.plates()[0].options();
  CHECK(o.point == Vec<2, double>(5, 4));
  CHECK(o.normal == Vec<2, double>(0, -1));
  CHECK(o.area == 4.0);  // the box's width, per metre in 2-D
  CHECK(o.contact_distance == 0.125);
  CHECK(o.porous);
  CHECK(o.target(3.0) == 12e3);
  // The servo is the one setup/servo.hpp matches to the layer (the box's height) and the step.
  CHECK(o.servo);
  CHECK(o.servo_gain == matched_servo_gain(soil, water, 2.0, 0.25, dt));
  CHECK(o.servo_impedance == servo_design(soil, water, 2.0).impedance);

  // A dry box's plate is matched to the skeleton alone: Z = ρ_s c_p.
  BoxFaces<2> dry;
  dry.upper(1) = face::plate(12e3, false);
  auto d = make_box_boundaries<2>(dry, box, soil, dt);
  const double rho_s = (1 - soil.porosity) * soil.grain_density;
  CHECK(d.plates()[0].options().servo_impedance ==
        Approx(rho_s * std::sqrt((soil.lambda + 2 * soil.shear_modulus) / rho_s)).epsilon(1e-14));
}

// A saturated box's face::free_surface() is a drained free surface for the skeleton, not a
// wall: its soil ghosts carry the antisymmetric stress −σ′ of their source (σ′ passes through
// zero on the plane) and the source's velocity, beside a no-slip base as beside a free-slip
// one. Mirrored as a wall, the ghost would continue σ′ (no-slip) or reflect it (free-slip), and
// a tilted layer's top row carried the shear of a wall (docs/validation.md, "The infinite
// slope").
TEST_CASE("box faces: a saturated box's free surface makes free-surface soil ghosts, not a wall's", "[setup][faces]") {
  const SoilMaterial soil;
  const WaterMaterial water;
  const Box2 box{Vec<2, double>::Zero(), Vec<2, double>(2, 1), 0.25};
  for (const bool rough : {true, false}) {
    BoxFaces<2> faces;
    faces.sides_and_base(face::wall(rough));
    faces.upper(1) = face::free_surface();
    auto m = make_saturated_box<2>(soil, water, box);
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      Mat3<double>& s = m.soil.get<field::EffectiveStress>(i);
      s << -3000, 700, 0, 700, -5000, 0, 0, 0, -2000;
      m.soil.get<field::Velocity>(i) = Vec<2, double>(0.01, 0.002);
    }
    auto walls = make_box_boundaries<2>(faces, box, soil, water);
    m.soil.clear_halo();
    m.soil_halo.clear();
    walls.soil_halo(m);
    const index_t owned = m.soil.owned_size();
    long free_ghosts = 0;
    for (index_t g = owned; g < m.soil.size(); ++g) {
      // The top face is plane 3 (lower x, upper x, lower y, upper y); its single mirrors only.
      if (m.soil_halo.planes[std::size_t(g - owned)] != 1u << 3) continue;
      const index_t src = m.soil_halo.source[std::size_t(g - owned)];
      CHECK(m.soil.get<field::EffectiveStress>(g) == -m.soil.get<field::EffectiveStress>(src));
      CHECK(m.soil.get<field::Velocity>(g) == m.soil.get<field::Velocity>(src));
      CHECK(m.soil.get<field::Position>(g)[1] == Approx(2 * box.hi[1] - m.soil.get<field::Position>(src)[1]));
      ++free_ghosts;
    }
    CHECK(free_ghosts > 0);
  }
}

TEST_CASE("box faces: in 3-D a plate's area is its face's, and errors name the z faces", "[setup][faces]") {
  const SoilMaterial soil;
  const BoxLattice<3> box{Vec<3, double>::Zero(), Vec<3, double>(2, 3, 4), 0.5};
  BoxFaces<3> faces;
  faces.lower(2) = face::plate(5e3, false);
  auto b = make_box_boundaries<3>(faces, box, soil, 1e-3);
  REQUIRE(b.plates().size() == 1);
  CHECK(b.plates()[0].options().area == 6.0);
  CHECK(b.plates()[0].options().normal == Vec<3, double>(0, 0, 1));
  faces.lower(2) = face::wall(false, true);
  CHECK(message_of([&] { (void)make_box_boundaries<3>(faces, box, soil); }) ==
        "make_box_boundaries: the lower z face (the base) is drained, but the box has no water");
}

TEST_CASE("box faces: a face that cannot be built is an error that names it", "[setup][faces]") {
  const SoilMaterial soil;
  const WaterMaterial water;
  const Box2 box{Vec<2, double>::Zero(), Vec<2, double>(2, 1), 0.25};
  BoxFaces<2> faces;
  faces.upper(1) = face::plate(nullptr);
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, soil, water, 1e-3); }) ==
        "make_box_boundaries: the upper y face (the top) is a plate without a traction");
  faces.upper(1) = face::plate(1e4);
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, soil, water); }) ==
        "make_box_boundaries: the upper y face (the top) is a servo plate: its gain needs the time step (dt > 0)");
  faces.upper(1) = face::wall(false, true);
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, soil); }) ==
        "make_box_boundaries: the upper y face (the top) is drained, but the box has no water");
  faces.upper(1) = face::wall();
  faces.lower(0) = face::free_surface();
  faces.lower(0).no_slip = true;
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, soil, water); }) ==
        "make_box_boundaries: the lower x face is a free surface; it cannot be no-slip");
  faces.lower(0) = face::wall();
  const Box2 flat{Vec<2, double>::Zero(), Vec<2, double>(2, 0), 0.25};
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, flat, soil, water); }) ==
        "make_box_boundaries: the box needs finite corners with lo < hi on every axis");
  SoilMaterial bad = soil;
  bad.porosity = 1.5;
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, bad, water); }).find("porosity") !=
        std::string::npos);
  CHECK_THROWS_AS(faces.lower(2), std::out_of_range);
}

TEST_CASE("box faces: a confined dry block under a plate reaches the oedometric stress", "[setup][faces]") {
  const SoilMaterial soil;
  const double sigma = 20e3, h = 2.0;
  const Loaded r = load_block(face::wall(), sigma);
  const double m_mod = soil.lambda + 2 * soil.shear_modulus;
  const double k0 = soil.lambda / m_mod;  // 0.25 for the paper's skeleton
  const double settle = sigma * h / m_mod;
  std::printf("[faces] confined: sigma_zz %.4g (-%.4g), sigma_xx/sigma_zz %.4f (K0 %.4f), settlement %.4g m (%.4g)\n",
              r.szz, sigma, r.sxx / r.szz, k0, r.settlement, settle);
  CHECK(r.szz == Approx(-sigma).epsilon(0.01));
  CHECK(r.sxx / r.szz == Approx(k0).epsilon(0.02));
  CHECK(r.settlement == Approx(settle).epsilon(0.01));
}

TEST_CASE("box faces: an unconfined dry block under a plate carries no lateral stress", "[setup][faces]") {
  const double sigma = 20e3;
  const Loaded r = load_block(face::free_surface(), sigma);
  std::printf("[faces] unconfined: sigma_zz %.4g (-%.4g), interior sigma_xx %.3g, largest |sigma_xx| %.3g\n", r.szz,
              sigma, r.sxx, r.sxx_worst);
  CHECK(r.szz == Approx(-sigma).epsilon(0.01));
  CHECK(std::abs(r.sxx) <= 0.02 * sigma);
  CHECK(r.sxx_worst <= 0.05 * sigma);
}

namespace {

// A saturated column under a porous plate, sides either free-slip walls or periodic, stepped
// with the paper's terms. With a state that does not vary across the column the two are the
// same problem: a free-slip wall's images of a laterally uniform row are where the periodic
// images are, with the same fields (the lattice sits half a spacing from the faces). So every
// particle's pressure and the plate's displacement must agree to round-off; the periodic
// seam beside the plate and the base needs its corner images for that.
template <int Dim>
struct ColumnState {
  std::vector<double> pressure;
  double settlement = 0;
};

template <int Dim, bool periodic>
ColumnState<Dim> run_column(int steps) {
  const SoilMaterial soil;
  const WaterMaterial water;
  const double dd = 0.25;
  Vec<Dim, double> hi = Vec<Dim, double>::Constant(6 * dd);  // wider than two supports (2 × 2.4 Δd)
  hi[Dim - 1] = 2.5;
  const BoxLattice<Dim> box{Vec<Dim, double>::Zero(), hi, dd};
  auto m = make_saturated_box<Dim>(soil, water, box, 0.0);
  BoxFaces<Dim> faces;
  for (int d = 0; d + 1 < Dim; ++d) faces.lower(d) = faces.upper(d) = periodic ? face::periodic() : face::wall();
  faces.upper(Dim - 1) = face::plate(10e3);
  using B = std::conditional_t<periodic, PeriodicBoxBoundaries<Dim>, BoxBoundaries<Dim>>;
  using Step = PaperMixtureStep<B, VelocityVerlet>;
  auto make = [&](double dt) {
    if constexpr (periodic)
      return B(make_periodic_box_boundaries<Dim>(faces, box, soil, water, dt));
    else
      return B(make_box_boundaries<Dim>(faces, box, soil, water, dt));
  };
  const double dt = Step(make(1e-4)).time_step(m).dt;
  Step step(make(dt));
  for (int s = 0; s < steps; ++s) step.step(m, dt);
  ColumnState<Dim> out;
  for (index_t a = 0; a < m.water.owned_size(); ++a) out.pressure.push_back(m.water.template get<field::Pressure>(a));
  out.settlement = step.plate(0).displacement();
  return out;
}

template <int Dim>
void check_periodic_column(int steps) {
  const ColumnState<Dim> walls = run_column<Dim, false>(steps);
  const ColumnState<Dim> periodic = run_column<Dim, true>(steps);
  REQUIRE(walls.pressure.size() == periodic.pressure.size());
  double worst = 0;
  for (std::size_t a = 0; a < walls.pressure.size(); ++a)
    worst = std::max(worst, std::abs(walls.pressure[a] - periodic.pressure[a]) / 10e3);
  INFO("settlement " << walls.settlement << " m with walls, " << periodic.settlement
                     << " m periodic; largest pressure difference " << worst << " of the load");
  REQUIRE(walls.settlement > 0);
  CHECK(std::abs(walls.settlement - periodic.settlement) <= 1e-9 * walls.settlement);
  CHECK(worst <= 1e-9);
}

}  // namespace

TEST_CASE("box faces: a periodic column under a plate is the free-slip column", "[setup][faces][periodic]") {
  SECTION("2-D") { check_periodic_column<2>(300); }
  SECTION("3-D, periodic along x and y") { check_periodic_column<3>(60); }
}

TEST_CASE("box faces: a periodic face needs its opposite and the periodic builder", "[setup][faces][periodic]") {
  const SoilMaterial soil;
  const Box2 box{Vec<2, double>::Zero(), Vec<2, double>(2, 1), 0.25};
  BoxFaces<2> faces;
  faces.lower(0) = face::periodic();
  CHECK(message_of([&] { (void)make_periodic_box_boundaries<2>(faces, box, soil); }) ==
        "make_box_boundaries: the lower x face is periodic, but the opposite face is not");
  faces.upper(0) = face::periodic();
  CHECK(message_of([&] { (void)make_box_boundaries<2>(faces, box, soil); }) ==
        "make_box_boundaries: the lower x face is periodic: build the boundaries with make_periodic_box_boundaries "
        "(PeriodicBoxBoundaries), which adds the periodic images");
  CHECK(message_of([&] { (void)make_periodic_box_boundaries<2>(faces, box, soil); }).empty());
}
