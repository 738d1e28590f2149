// What the soil ghosts of a drained plate continue (DrainedGhosts), in the nearly undrained
// limit: the paper's layer in a 2 m strip between free-slip walls at k = 1e-6 m/s, 0.5 s after
// the step load. Biot's drained boundary layer is then √(c_v t) = √(1.28e-3 · 0.5) = 2.5 cm
// deep, so every particle row (the top one is Δd/2 = 0.25 m below the plate) should hold
// Biot's undrained p₀ = σ/(1 + nM/K_f) and the skeleton the rest, σ′_yy = −(σ − p₀), uniform
// with depth (erfc(0.25 / 0.05) ≈ 1.5e-12).
//  - With the effective stress continued alone, the drained plate's pressure jump is a force
//    on the top rows that the centred stress divergence balances with a stress alternating row
//    by row (±4 kPa about −6.55 kPa), and the top row keeps about 64 % of p₀.
//  - With the total stress continued, the bounds: the top row's pressure within 15 % of p₀,
//    and below the plate no row's σ′_yy departs from the mean of its two neighbours by more
//    than 15 % of σ − p₀ (the odd–even mode made it about 100 %).
#include <sphmix/scenario/consolidation_setup.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

using namespace sphmix;

namespace {

struct DrainedRows {
  std::vector<double> p;    // water pressure, row means, from the top
  std::vector<double> syy;  // soil σ′_yy, row means, from the top
};

DrainedRows run_low_k(DrainedGhostsSetting ghosts) {
  ConsolidationScenario s;
  s.geometry.width = 2.0;
  s.soil.conductivity = 1e-6;
  s.numerics.drained_ghosts = ghosts;
  auto m = make_consolidation_mixture(s);
  const double dt = consolidation_time_step(s, m).dt;
  auto step = make_consolidation_step(s, dt);
  while (m.time < 0.5 - 1e-12) step.step(m, std::min(dt, 0.5 - m.time));
  step.evaluate(m);  // pressures of the final state
  auto row_means = [&](const auto& set, auto value) {
    std::map<long, std::pair<double, int>> by;  // row index from the top → (sum, count)
    for (index_t i = 0; i < set.owned_size(); ++i) {
      const double depth = s.geometry.height - set.template get<field::Position>(i)[1];
      const long r = std::lround(depth / s.geometry.spacing - 0.5);
      by[r].first += value(i);
      by[r].second += 1;
    }
    std::vector<double> out;
    for (const auto& kv : by) out.push_back(kv.second.first / kv.second.second);
    return out;
  };
  DrainedRows rows;
  rows.p = row_means(m.water, [&](index_t a) { return m.water.template get<field::Pressure>(a); });
  rows.syy = row_means(m.soil, [&](index_t i) { return m.soil.template get<field::EffectiveStress>(i)(1, 1); });
  return rows;
}

}  // namespace

TEST_CASE("total-stress ghosts at a drained plate: no odd-even skeleton stress, the top rows keep p0 at low k",
          "[boundary][drained][lowk]") {
  const ConsolidationScenario s;
  const double kf = s.water_bulk_modulus();
  const double p0 = s.load.stress / (1.0 + s.soil.porosity * s.constrained_modulus() / kf);
  const double sv = s.load.stress - p0;  // |σ′_yy| the skeleton carries
  auto worst_alternation = [&](const DrainedRows& r) {
    double w = 0;
    for (std::size_t k = 1; k + 1 < std::min<std::size_t>(r.syy.size(), 12); ++k)
      w = std::max(w, std::abs(r.syy[k] - 0.5 * (r.syy[k - 1] + r.syy[k + 1])) / sv);
    return w;
  };
  const DrainedRows eff = run_low_k(DrainedGhostsSetting::effective_stress);
  const DrainedRows tot = run_low_k(DrainedGhostsSetting::total_stress);
  std::printf("[drained ghosts] k = 1e-6 m/s, 0.5 s, p0 = %.0f Pa: top-row p / p0 effective %.3f, total %.3f; "
              "worst odd-even sigma'_yy / (sigma - p0) effective %.3f, total %.3f\n",
              p0, eff.p[0] / p0, tot.p[0] / p0, worst_alternation(eff), worst_alternation(tot));
  CHECK(std::abs(tot.p[0] - p0) <= 0.15 * p0);
  CHECK(worst_alternation(tot) <= 0.15);
  // Deeper than the kernel's reach of the plate (2h = 1.2 m), every row holds p₀ within 2 %.
  for (std::size_t k = 4; k < tot.p.size(); ++k) CHECK(std::abs(tot.p[k] - p0) <= 0.02 * p0);
}

// numerics.drained_ghosts = "auto" (the default) picks the total stress where the conductivity
// is below the implicit drag's leak conductivity k_leak = f n g Δt, f = nρ̃_f/(nρ̃_f + (1 − n)ρ̃_s):
// for the paper's materials and Δt = 1 ms, f = 330/1670 and k_leak = 6.397e-4 m/s.
TEST_CASE("drained ghosts: auto picks the total stress below the leak conductivity", "[drained-ghosts]") {
  ConsolidationScenario s;
  const double f = 0.33 * 1000.0 / (0.33 * 1000.0 + 0.67 * 2000.0);
  const double leak = f * 0.33 * 9.81 * 1e-3;
  REQUIRE(leak == Approx(6.397e-4).epsilon(1e-3));
  auto pick = [&](double k) {
    s.soil.conductivity = k;
    return pick_drained_ghosts(s, 1e-3);
  };
  CHECK(pick(0.99 * leak).ghosts == DrainedGhosts::total_stress);
  CHECK_THAT(pick(0.99 * leak).why, Catch::Contains("below the implicit drag's leak conductivity"));
  CHECK(pick(1.01 * leak).ghosts == DrainedGhosts::effective_stress);
  CHECK(pick(0.01).ghosts == DrainedGhosts::effective_stress);  // the paper's case
  // With the explicit drag there is no leak to answer.
  s.numerics.drag = terms::DragIntegration::explicit_;
  CHECK(pick(1e-7).ghosts == DrainedGhosts::effective_stress);
  // A setting other than "auto" is kept whatever the conductivity.
  s.numerics.drag = terms::DragIntegration::implicit;
  s.numerics.drained_ghosts = DrainedGhostsSetting::effective_stress;
  CHECK(pick(1e-7).ghosts == DrainedGhosts::effective_stress);
  s.numerics.drained_ghosts = DrainedGhostsSetting::total_stress;
  CHECK(pick(0.1).ghosts == DrainedGhosts::total_stress);
  // The step the policy is made with carries the pick.
  s.numerics.drained_ghosts = DrainedGhostsSetting::automatic;
  s.soil.conductivity = 1e-6;
  CHECK(make_consolidation_step(s, 1e-3).drained_ghosts == DrainedGhosts::total_stress);
  s.soil.conductivity = 0.01;
  CHECK(make_consolidation_step(s, 1e-3).drained_ghosts == DrainedGhosts::effective_stress);
}
