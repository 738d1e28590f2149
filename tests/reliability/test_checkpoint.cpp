// Checkpoint/restart: a run continued from a checkpoint in a fresh mixture and stepping policy
// is bit for bit the uninterrupted run (every particle field, the servo drained plate's state
// and history, the drained water); truncated and corrupted files are rejected by name.
#include "../io/scratch_dir.hpp"
#include "common.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace sphmix;
using Catch::Matchers::Contains;
using sphmix_test::Run;

namespace {

// Index and label of the first field where two particle sets differ (bitwise, via ==), or "".
template <class Set>
std::string first_difference(const Set& a, const Set& b) {
  if (a.owned_size() != b.owned_size()) return "owned size";
  std::string found;
  a.for_each_field([&](auto tag, const auto& ca) {
    if (!found.empty()) return;
    const auto& cb = b.template get<decltype(tag)>();
    for (std::size_t i = 0; i < a.owned_size(); ++i) {
      if (!(ca[i] == cb[i])) {
        found = std::string(decltype(tag)::label) + " of particle " + std::to_string(i);
        return;
      }
    }
  });
  return found;
}

void require_same_plate(const Plate<2>::State& a, const Plate<2>::State& b) {
  CHECK(a.point == b.point);
  CHECK(a.origin == b.origin);
  CHECK(a.reaction == b.reaction);
  CHECK(a.velocity == b.velocity);
  CHECK(a.ghost_force == b.ghost_force);
  CHECK(a.stress == b.stress);
  CHECK(a.removed_mass == b.removed_mass);
  CHECK(a.max_penetration == b.max_penetration);
  CHECK(a.servo_integral == b.servo_integral);
  CHECK(a.contact_sizes == b.contact_sizes);
  CHECK(a.soil_contact == b.soil_contact);
  CHECK(a.water_contact == b.water_contact);
  REQUIRE(a.history.size() == b.history.size());
  bool same = true;
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    const auto& x = a.history[k];
    const auto& y = b.history[k];
    same = same && x.time == y.time && x.stress == y.stress && x.target == y.target &&
           x.displacement == y.displacement && x.velocity == y.velocity;
  }
  CHECK(same);
}

constexpr long kTotal = 240;

// Variant 0: the paper's case (free-slip walls, frictionless plate, velocity Verlet, whose
// rates carry from one step into the next). Variant 1: no-slip walls and plate friction 0.5,
// so that the plate's tangential contact rows (carried into the next step's predictor) are not
// zero and must be restored too. Variant 2: the paper's case with the midpoint scheme.
ConsolidationScenario variant(int k) {
  ConsolidationScenario s = sphmix_test::coarse_scenario();
  if (k == 1) {
    s.walls.slip = Slip::none;
    s.load.friction = 0.5;
  }
  if (k == 2) s.numerics.integrator = IntegratorKind::midpoint;
  return s;
}

// The uninterrupted reference of each variant, computed once.
Run& reference(int k = 0) {
  static std::map<int, std::unique_ptr<Run>> runs;
  auto& r = runs[k];
  if (!r) {
    r = std::make_unique<Run>(variant(k));
    r->advance(kTotal);
  }
  return *r;
}

}  // namespace

TEST_CASE("a restarted run continues bit for bit, servo drained plate included", "[checkpoint][restart]") {
  // Checkpoints right after an extra evaluation (step 100), in the middle of a Verlet-list
  // period (step 113), and just before the end (step 239); the friction variant at the first step from 173 on whose
  // contact rows have a tangential part.
  const auto [k, at] = GENERATE(table<int, long>({{0, 100L}, {0, 113L}, {0, kTotal - 1}, {1, 173L}, {2, 113L}}));
  Run& a = reference(k);
  // The run must exercise what is restored: the servo has moved the plate, water has drained
  // through it (after step 111: after the first checkpoint, before the others) and the load
  // is close to σ.
  REQUIRE(a.plate().displacement() > 0);
  REQUIRE(a.plate().removed_water_mass() > 0);
  REQUIRE(a.plate().measured_stress() > 0.5 * a.s.load.stress);

  Run b(variant(k));
  b.advance(at);
  if (k == 1) {
    // With friction the contact rows carried into the next step have a tangential part. The
    // plate's contact with the skeleton comes and goes from step to step (the servo holds it
    // within a few micrometres), and on which steps depends on round-off: step on from `at`
    // to the first step whose rows have a tangential part.
    auto tangential = [&b] {
      const auto rows = b.plate().state().soil_contact;
      return std::any_of(rows.begin(), rows.end(), [](const auto& row) { return row.second[0] != 0.0; });
    };
    while (!tangential() && b.steps < at + 20) b.advance(1);
    REQUIRE(tangential());
  }
  const long at_checkpoint = b.steps;
  const double removed_at_checkpoint = b.plate().removed_water_mass();
  const std::string bytes = b.checkpoint();

  Run c(variant(k));  // a fresh process, in effect
  c.restore(bytes);
  REQUIRE(c.steps == at_checkpoint);
  REQUIRE(c.m.time == b.m.time);
  c.advance(kTotal - at_checkpoint);

  INFO("variant " << k << ", checkpoint after step " << at_checkpoint);
  CHECK(c.m.time == a.m.time);
  CHECK(first_difference(a.m.soil, c.m.soil) == "");
  CHECK(first_difference(a.m.water, c.m.water) == "");
  require_same_plate(a.plate().state(), c.plate().state());
  CHECK(c.plate().water_mass_inside(c.m) == a.plate().water_mass_inside(a.m));
  // Drained after the restart (100) or before the checkpoint (113, 239).
  if (at == 100) CHECK(removed_at_checkpoint == 0);
  if (at != 100) CHECK(removed_at_checkpoint > 0);
  CHECK(a.m.water.owned_size() == a.m.soil.owned_size() - 1);  // one water particle drained
}

TEST_CASE("the comparison is sensitive: restoring the particles without the plate diverges", "[checkpoint][restart]") {
  // The control for the test above: the same restart with the plate left as a fresh plate
  // (at its initial position, at rest, no measured stress) must not reproduce the reference.
  Run& a = reference();
  Run b(sphmix_test::coarse_scenario());
  b.advance(113);
  const std::string bytes = b.checkpoint();
  Run c(sphmix_test::coarse_scenario());
  const Plate<2>::State fresh = c.plate().state();
  c.restore(bytes);
  c.plate().set_state(fresh);
  c.advance(kTotal - 113);
  CHECK_FALSE(first_difference(a.m.soil, c.m.soil).empty());
  CHECK(c.plate().displacement() != a.plate().displacement());
}

TEST_CASE("the comparison is sensitive: velocity Verlet restarted without its carried rates diverges",
          "[checkpoint][restart]") {
  // Evaluating afresh at the restored state gives the rates at the corrected end-of-step state,
  // not those the uninterrupted run carries (evaluated at the step's prediction).
  Run& a = reference();
  REQUIRE(a.step.kind() == IntegratorKind::velocity_verlet);
  Run b(sphmix_test::coarse_scenario());
  b.advance(113);
  REQUIRE(b.step.rates_cached());
  const std::string bytes = b.checkpoint();
  Run c(sphmix_test::coarse_scenario());
  c.restore(bytes, false);
  c.advance(kTotal - 113);
  CHECK_FALSE(first_difference(a.m.soil, c.m.soil).empty());
}

TEST_CASE("checkpoint files: round trip, truncation and corruption", "[checkpoint]") {
  sphmix_test::ScratchDir dir("checkpoint");
  Run r(sphmix_test::coarse_scenario());
  r.advance(20);
  const std::string bytes = r.checkpoint();
  const auto expect = mixture_checkpoint_expect<ConsolidationMixture>(fnv1a64(results_fingerprint_text(r.s)));
  const auto path = dir / "run.ckpt";
  auto write = [&](const std::string& content) { std::ofstream(path, std::ios::binary) << content; };

  SECTION("written atomically and read back") {
    CheckpointWriter w(mixture_checkpoint_header(r.m, expect.scenario_hash));
    save_mixture(w, r.m);
    w.write(path);
    REQUIRE(dir.files() == std::vector<std::string>{"run.ckpt"});  // no temporary left
    const CheckpointReader in = CheckpointReader::open(path, expect);
    CHECK(in.header().soil_count == r.m.soil.owned_size());
    CHECK(in.header().water_count == r.m.water.owned_size());
    CHECK(in.header().dimension == 2);
    CHECK(in.header().scalar_size == 8);
  }
  SECTION("truncated anywhere: named as truncated") {
    for (const std::size_t keep :
         {std::size_t(0), std::size_t(7), std::size_t(71), bytes.size() / 2, bytes.size() - 1}) {
      write(bytes.substr(0, keep));
      INFO("kept " << keep << " of " << bytes.size() << " bytes");
      CHECK_THROWS_AS(CheckpointReader::open(path, expect), CheckpointError);
      CHECK_THROWS_WITH(CheckpointReader::open(path, expect), Contains(path.string()) && Contains("truncated"));
    }
  }
  SECTION("one byte flipped: rejected, in the payload by the checksum") {
    std::string bad = bytes;
    bad[bytes.size() / 2] ^= 0x01;
    write(bad);
    CHECK_THROWS_WITH(CheckpointReader::open(path, expect),
                      Contains(path.string()) && Contains("checksum mismatch") && Contains("corrupted"));
    // Every sampled position, header and checksum included, is caught by one check or another.
    for (std::size_t k = 0; k < bytes.size(); k += bytes.size() / 97 + 1) {
      std::string flipped = bytes;
      flipped[k] ^= 0x40;
      INFO("byte " << k << " flipped");
      CHECK_THROWS_AS(CheckpointReader(flipped, "memory", expect), CheckpointError);
    }
  }
  SECTION("wrong magic, version, scenario, dimension, scalar size") {
    std::string bad = bytes;
    bad[0] = 'X';
    CHECK_THROWS_WITH(CheckpointReader(bad, "f.ckpt", expect), Contains("f.ckpt: not a sphmix checkpoint"));
    bad = bytes;
    bad[8] = 9;
    CHECK_THROWS_WITH(CheckpointReader(bad, "f.ckpt", expect), Contains("format version 9"));
    auto other = expect;
    other.scenario_hash ^= 1;
    CHECK_THROWS_WITH(CheckpointReader(bytes, "f.ckpt", other), Contains("different scenario"));
    other = expect;
    other.dimension = 3;
    CHECK_THROWS_WITH(CheckpointReader(bytes, "f.ckpt", other), Contains("dimension 2") && Contains("dimension 3"));
    other = expect;
    other.scalar_size = 4;
    CHECK_THROWS_WITH(CheckpointReader(bytes, "f.ckpt", other), Contains("8-byte scalars"));
  }
  SECTION("a missing or wrongly sized section is named, and the mixture is left as it was") {
    CheckpointWriter w(mixture_checkpoint_header(r.m, expect.scenario_hash));
    save_particles(w, "soil", r.m.soil);
    const CheckpointReader in(w.bytes(), "f.ckpt", expect);
    CHECK_THROWS_WITH(load_mixture(in, r.m), Contains("f.ckpt: section 'mixture.soil_search.valid' is missing"));
    auto fewer = r.m.soil;
    const std::size_t before = fewer.owned_size();
    CHECK_THROWS_WITH(load_particles(in, "soil", fewer, before + 1), Contains("section 'soil.global_id' has"));
    CHECK(fewer.owned_size() == before);
  }
}

TEST_CASE("scenario fingerprints: neutral keys do not count, others are named", "[checkpoint][scenario]") {
  ConsolidationScenario a = sphmix_test::coarse_scenario();
  ConsolidationScenario b = a;
  b.output.directory = "elsewhere";
  b.numerics.threads = 3;
  b.output.checkpoint_interval = 0.5;
  CHECK(results_fingerprint_text(a) == results_fingerprint_text(b));
  b.numerics.end_time = 2.5;
  CHECK(fingerprint_difference(results_fingerprint_text(a), results_fingerprint_text(b)) ==
        "numerics.end_time = 10.0 in the checkpoint, 2.5 in this run");
}
