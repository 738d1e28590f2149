// No-slip and free-slip ghost walls against the tractions they must carry, and the ghosts a
// plate makes beside a no-slip wall.
//
// A body under a uniform effective stress σ′ (with a shear component τ) is in equilibrium in
// a box whose walls supply the traction σ′·n on every face: the tangential part τ per unit
// length is what a no-slip wall carries, and what a free-slip wall cannot carry. On the left
// face (outward normal of the soil −e_x) the wall exerts the traction σ′·(−e_x) = −(σ′_xx, τ)
// per unit length on the soil, so over a wall of length H the force −(σ′_xx, τ) H (compression
// negative: a compressed body is pushed away from the wall).
#include "common.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace sphmix;
using namespace sphmix::test;

namespace {

using WallStep = SteppingPolicy<Boundaries<MirrorWalls<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                                terms::EffectiveStressDivergence>;

constexpr double kBoxSpacing = 0.1, kBoxWidth = 1.0, kBoxHeight = 1.0;
constexpr double kNormal = -10e3;  // σ′_xx = σ′_yy = σ′_zz [Pa]
constexpr double kTau = 5e3;       // σ′_xy [Pa]

struct ShearBox {
  double max_acc = 0;  // largest soil acceleration [m/s²]
  double acc_scale = 0;  // τ/(ρ_s Δd): a wall column's acceleration were τ not reacted
  Vec<2, double> left_force = Vec<2, double>::Zero();  // force of the left wall's ghosts on the soil [N/m]
  Vec<2, double> left_force_single = Vec<2, double>::Zero();  // the same, its images through it alone
};

// A dry 1 m × 1 m block under σ′, in a closed box of ghost walls (left, right, bottom, top:
// planes 0–3), at rest; one evaluation of the rates.
ShearBox shear_box(Slip slip) {
  const Material mat;
  auto m = make_block(mat, kBoxSpacing, Vec<2, double>(0, 0), Vec<2, double>(kBoxWidth, kBoxHeight), false);
  Mat3<double> s = kNormal * Mat3<double>::Identity();
  s(0, 1) = s(1, 0) = kTau;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) m.soil.get<field::EffectiveStress>(i) = s;
  std::vector<WallPlane<2>> walls{{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                  {Vec<2, double>(kBoxWidth, 0), Vec<2, double>(-1, 0)},
                                  {Vec<2, double>(0, 0), Vec<2, double>(0, 1)},
                                  {Vec<2, double>(0, kBoxHeight), Vec<2, double>(0, -1)}};
  WallStep step(Boundaries<MirrorWalls<2>>(MirrorWalls<2>(walls, slip)), terms::MassAndPorosity{},
                terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{});
  step.evaluate(m);
  ShearBox out;
  const auto& x = m.soil.get<field::Position>();
  const auto& mass = m.soil.get<field::Mass>();
  const auto& rho = m.soil.get<field::Density>();
  const auto& sig = m.soil.get<field::EffectiveStress>();
  const index_t owned = m.soil.owned_size();
  for (index_t i = 0; i < owned; ++i) out.max_acc = std::max(out.max_acc, m.soil_acc[i].norm());
  out.acc_scale = kTau / (rho[0] * kBoxSpacing);
  // The pair force of EffectiveStressDivergence between an owned particle and a ghost of the
  // left wall (its images through that plane, alone or at a corner).
  for (index_t i = 0; i < owned; ++i) {
    const Mat<2, double> si = sig[i].topLeftCorner<2, 2>() * m.soil_correction[i] / (rho[i] * rho[i]);
    m.soil_soil.for_each(i, x, x, [&](const auto& pr) {
      const index_t j = pr.j;
      const unsigned bits = m.soil_halo.planes_of(j, owned);
      if (!(bits & 1u)) return;
      const Mat<2, double> sj = sig[j].topLeftCorner<2, 2>() * m.soil_correction[j] / (rho[j] * rho[j]);
      const Vec<2, double> f = mass[i] * mass[j] * (si + sj) * pr.grad();
      out.left_force += f;
      if (bits == 1u) out.left_force_single += f;
    });
  }
  std::printf("[no-slip] %s walls, uniform stress (%.0f, %.0f; %.0f) Pa: max |a| = %.3e m/s^2 (%.3e of tau/(rho dd)); "
              "left wall's force (%.3f, %.3f) N/m (its own images: (%.3f, %.3f)), -(sigma'_xx, tau) H = (%.3f, %.3f)\n",
              slip == Slip::none ? "no-slip" : "free-slip", kNormal, kNormal, kTau, out.max_acc,
              out.max_acc / out.acc_scale, out.left_force.x(), out.left_force.y(), out.left_force_single.x(),
              out.left_force_single.y(), -kNormal * kBoxHeight, -kTau * kBoxHeight);
  return out;
}

}  // namespace

TEST_CASE("a no-slip box holds a uniform shear stress at rest: its walls carry the shear", "[boundary][walls][slip]") {
  const ShearBox b = shear_box(Slip::none);
  // Equilibrium to round-off: the ghosts continue the stress unchanged across every wall and
  // corner, and complete every support, so the lattice sums of the kernel gradient vanish.
  CHECK(b.max_acc <= 1e-9 * b.acc_scale);
  // The left wall's images exert the traction −(σ′_xx, τ) H on the soil: the normal part and the
  // shear.
  CHECK(b.left_force.x() == Approx(-kNormal * kBoxHeight).epsilon(1e-9));
  CHECK(b.left_force.y() == Approx(-kTau * kBoxHeight).epsilon(1e-9));
}

TEST_CASE("a free-slip wall carries no shear", "[boundary][walls][slip]") {
  const ShearBox b = shear_box(Slip::free);
  // Its own images (reflected stress, −τ) exert the normal traction and no tangential one, so
  // the shear beside the wall is not reacted and the wall columns accelerate along it. (The
  // corner images, reflected twice, carry +τ again.)
  CHECK(b.left_force_single.y() == Approx(0).margin(1e-9 * kTau * kBoxHeight));
  CHECK(b.max_acc >= 0.1 * b.acc_scale);
}

// A plate in a box of no-slip walls (GhostBox: left, right and bottom walls, planes 0–2; the
// plate on top, plane 3) moving down at v_p. The plate's ghosts are free-slip (its tangential
// traction is its contact's friction); the walls' are no-slip; a corner image beside the plate
// is the wall's image of the plate's image (the walls go on past the plate).
TEST_CASE("beside no-slip walls a plate's ghosts are free-slip, and the corner images are the walls' images of "
          "the plate's",
          "[boundary][walls][slip][plate]") {
  using PlateStep = SteppingPolicy<Boundaries<GhostBox<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                                   terms::EffectiveStressDivergence>;
  const Material mat;
  const double dd = 0.1, side = 0.6;
  auto m = make_block(mat, dd, Vec<2, double>(0, 0), Vec<2, double>(side, side), false);
  const Vec<2, double> v(0.3, -0.2);  // every particle's velocity [m/s]
  Mat3<double> s = kNormal * Mat3<double>::Identity();
  s(0, 1) = s(1, 0) = kTau;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    m.soil.get<field::Velocity>(i) = v;
    m.soil.get<field::EffectiveStress>(i) = s;
  }
  std::vector<WallPlane<2>> walls{{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                  {Vec<2, double>(side, 0), Vec<2, double>(-1, 0)},
                                  {Vec<2, double>(0, 0), Vec<2, double>(0, 1)}};
  Plate<2>::Options top;
  top.point = Vec<2, double>(0, side);
  top.normal = Vec<2, double>(0, -1);
  top.area = side;
  top.contact_distance = 0.5 * dd;
  PlateStep step(Boundaries<GhostBox<2>>(GhostBox<2>(walls, {Plate<2>(top)}, Slip::none)), terms::MassAndPorosity{},
                 terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{});
  Plate<2>& plate = std::get<0>(step.boundaries().handlers).plates()[0];
  const double vp = -0.05;  // plate velocity along y [m/s]
  auto state = plate.state();
  state.velocity = Vec<2, double>(0, vp);
  plate.set_state(state);
  step.evaluate(m);

  const index_t owned = m.soil.owned_size();
  const unsigned left = 1u, plate_bit = 8u;
  // Expected image velocities: through the plate, the normal component reflected relative to
  // it; through a no-slip wall (at rest), reversed.
  const Vec<2, double> through_plate(v.x(), 2 * vp - v.y());
  int seen_plate = 0, seen_left = 0, seen_corner = 0;
  for (index_t g = owned; g < m.soil.size(); ++g) {
    const unsigned bits = m.soil_halo.planes[g - owned];
    const Vec<2, double> vg = m.soil.get<field::Velocity>(g);
    const double sxy = m.soil.get<field::EffectiveStress>(g)(0, 1);
    if (bits == plate_bit) {
      ++seen_plate;
      CHECK((vg - through_plate).norm() <= 1e-12);
      CHECK(sxy == Approx(-kTau));  // free-slip: no shear through the plate's ghosts
    } else if (bits == left) {
      ++seen_left;
      CHECK((vg + v).norm() <= 1e-12);
      CHECK(sxy == Approx(kTau));  // no-slip: the shear carried across
    } else if (bits == (left | plate_bit)) {
      ++seen_corner;
      CHECK((vg + through_plate).norm() <= 1e-12);
      CHECK(sxy == Approx(-kTau));
    }
  }
  CHECK(seen_plate > 0);
  CHECK(seen_left > 0);
  CHECK(seen_corner > 0);
}
