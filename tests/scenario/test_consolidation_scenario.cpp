#include <sphmix/scenario/consolidation.hpp>

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

using Catch::Matchers::Contains;
using sphmix::ConsolidationScenario;
using sphmix::parse_consolidation_scenario;
using sphmix::ScenarioError;
using sphmix::to_toml;
using sphmix::validate;

namespace {

const std::filesystem::path examples_dir = SPHMIX_CONSOLIDATION_EXAMPLES_DIR;

/// The message of the ScenarioError that parsing `text` throws ("" if none is thrown).
std::string parse_error(const std::string& text) {
  try {
    (void)parse_consolidation_scenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string validate_error(const ConsolidationScenario& s) {
  try {
    validate(s);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("defaults are the paper's case", "[scenario]") {
  const ConsolidationScenario s;
  CHECK(s.geometry.width == 20.0);
  CHECK(s.geometry.height == 10.0);
  CHECK(s.geometry.spacing == 0.5);
  CHECK(s.geometry.smoothing_ratio == 1.2);
  CHECK(s.soil.lambda == 5583e3);
  CHECK(s.soil.shear_modulus == 8375e3);
  CHECK(s.soil.grain_density == 2000.0);
  CHECK(s.soil.porosity == 0.33);
  CHECK(s.soil.conductivity == 0.01);
  CHECK(s.water.density == 1000.0);
  CHECK(s.water.sound_speed == 97.5);
  CHECK(s.water.viscosity == 1e-3);
  CHECK(s.load.stress == 15e3);
  CHECK(s.load.servo_gain == 0.0);
  CHECK(s.load.ramp_time == 0.0);
  CHECK(s.load.penetration_factor == 0.01);
  CHECK(s.load.friction == 0.0);
  CHECK(s.walls.slip == sphmix::Slip::free);
  CHECK(s.numerics.cfl == 0.25);
  CHECK(s.numerics.end_time == 10.0);
  CHECK(s.numerics.drag == sphmix::terms::DragIntegration::implicit);
  CHECK(s.numerics.density_diffusion == 0.1);
  CHECK(s.numerics.diffusion_form == sphmix::terms::DiffusionForm::antuono);
  CHECK(s.numerics.gravity == 0.0);
  CHECK(s.numerics.time_step == 0.0);
  CHECK(s.numerics.threads == 0);
  CHECK(s.numerics.drained_ghosts == sphmix::DrainedGhostsSetting::automatic);
  CHECK(s.output.directory == "consolidation-output");
  CHECK(s.output.profile_times == std::vector<double>{0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0});
  CHECK(s.output.profile_spacing == 0.5);
  CHECK(s.output.vtu_interval == 0.5);
  CHECK(s.output.history_interval == 0.01);
  CHECK_NOTHROW(validate(s));

  // Derived quantities (physics.md §2): M = 22.33 MPa, K_f = 9.51 MPa, ν ≈ 0.2.
  CHECK(s.constrained_modulus() == Approx(22.333e6));
  CHECK(s.water_bulk_modulus() == Approx(9.50625e6));
  CHECK(s.poisson_ratio() == Approx(0.2).epsilon(1e-4));
  CHECK(s.smoothing_length() == Approx(0.6));
  CHECK(s.stiffness_ratio() == Approx(9.50625e6 / (0.33 * 22.333e6)));
}

TEST_CASE("target stress: step or linear ramp", "[scenario]") {
  ConsolidationScenario s;
  CHECK(s.target_stress(0.0) == 15e3);
  CHECK(s.target_stress(1.0) == 15e3);
  s.load.ramp_time = 2.0;
  CHECK(s.target_stress(0.0) == 0.0);
  CHECK(s.target_stress(0.5) == Approx(3750.0));
  CHECK(s.target_stress(2.0) == 15e3);
  CHECK(s.target_stress(5.0) == 15e3);
}

TEST_CASE("examples/consolidation/paper.toml parses to the defaults", "[scenario]") {
  const auto s = sphmix::read_consolidation_scenario(examples_dir / "paper.toml");
  CHECK(s == ConsolidationScenario{});
}

TEST_CASE("examples/consolidation/near_incompressible.toml is near_incompressible()", "[scenario]") {
  const auto s = sphmix::read_consolidation_scenario(examples_dir / "near_incompressible.toml");
  auto expected = ConsolidationScenario::near_incompressible();
  CHECK(s.output.directory != expected.output.directory);  // its own output directory
  expected.output.directory = s.output.directory;
  CHECK(s == expected);
}

TEST_CASE("near_incompressible: K_f/(n M) >= 20 with a tidy sound speed", "[scenario]") {
  const auto s = ConsolidationScenario::near_incompressible();
  CHECK(s.stiffness_ratio() >= 20.0);
  CHECK(s.water.sound_speed == 400.0);  // √(20 n M/ρ̃_f) = 383.9 m/s, rounded up
  CHECK(std::sqrt(20.0 * s.soil.porosity * s.constrained_modulus() / s.water.density) > 380.0);
  CHECK_NOTHROW(validate(s));
  // Only the sound speed and the integrator (the midpoint scheme) differ from the paper's case.
  auto paper = ConsolidationScenario{};
  CHECK(paper.numerics.integrator == sphmix::IntegratorKind::velocity_verlet);
  CHECK(s.numerics.integrator == sphmix::IntegratorKind::midpoint);
  paper.water.sound_speed = s.water.sound_speed;
  paper.numerics.integrator = s.numerics.integrator;
  CHECK(paper == s);
  // The paper's own c_f is far from incompressible.
  CHECK(ConsolidationScenario{}.stiffness_ratio() < 2.0);
}

TEST_CASE("to_toml round-trips", "[scenario]") {
  SECTION("defaults") {
    const ConsolidationScenario s;
    CHECK(parse_consolidation_scenario(to_toml(s), "defaults") == s);
  }
  SECTION("near incompressible") {
    const auto s = ConsolidationScenario::near_incompressible();
    CHECK(parse_consolidation_scenario(to_toml(s), "near") == s);
  }
  SECTION("every value changed, awkward numbers and strings") {
    ConsolidationScenario s;
    s.geometry.width = 3.0;
    s.geometry.height = 0.9;
    s.geometry.spacing = 0.1;
    s.geometry.smoothing_ratio = 1.0 / 3.0 + 1.0;
    s.soil.lambda = -1.0e6;
    s.soil.shear_modulus = 1.234567890123e7;
    s.soil.grain_density = 2650.5;
    s.soil.porosity = 0.1 + 0.2;
    s.soil.conductivity = 1e-9;
    s.water.density = 998.2;
    s.water.sound_speed = 1480.0;
    s.water.viscosity = 0.0;
    s.load.stress = 1e5;
    s.load.servo_gain = 0.05;
    s.load.ramp_time = 0.75;
    s.load.penetration_factor = 0.0;
    s.load.friction = 0.3;
    s.walls.slip = sphmix::Slip::none;
    s.numerics.cfl = 0.5;
    s.numerics.end_time = 123.456;
    s.numerics.drag = sphmix::terms::DragIntegration::explicit_;
    s.numerics.density_diffusion = 0.0;
    s.numerics.diffusion_form = sphmix::terms::DiffusionForm::paper;
    s.numerics.gravity = 9.81;
    s.numerics.time_step = 2.5e-5;
    s.numerics.threads = 8;
    s.output.directory = "out dir/with \"quotes\", \\backslash\\ and\ttab";
    s.output.profile_times = {};
    s.output.profile_spacing = 0.05;
    s.output.vtu_interval = 1e-3;
    s.output.history_interval = 7.0;
    REQUIRE_NOTHROW(validate(s));
    const std::string text = to_toml(s);
    CHECK(parse_consolidation_scenario(text, "changed") == s);
    // Output is stable.
    CHECK(to_toml(parse_consolidation_scenario(text, "changed")) == text);
  }
}

TEST_CASE("missing keys keep defaults; integers are accepted for numbers", "[scenario]") {
  CHECK(parse_consolidation_scenario("", "empty") == ConsolidationScenario{});
  const auto s = parse_consolidation_scenario("[geometry]\nwidth = 10\n[numerics]\nthreads = 4\n", "partial");
  ConsolidationScenario expected;
  expected.geometry.width = 10.0;
  expected.numerics.threads = 4;
  CHECK(s == expected);
  const auto inline_tables = parse_consolidation_scenario("soil = { porosity = 0.4 }\n", "inline");
  CHECK(inline_tables.soil.porosity == 0.4);
}

TEST_CASE("value errors name the key, the value and the allowed range", "[scenario]") {
  SECTION("porosity 1.2") {
    const auto msg = parse_error("[soil]\nporosity = 1.2\n");
    CHECK_THAT(msg, Contains("bad.toml:2:12"));
    CHECK_THAT(msg, Contains("soil.porosity"));
    CHECK_THAT(msg, Contains("1.2"));
    CHECK_THAT(msg, Contains("(0, 1)"));
  }
  SECTION("negative conductivity") {
    const auto msg = parse_error("[soil]\nconductivity = -0.01\n");
    CHECK_THAT(msg, Contains("bad.toml:2:"));
    CHECK_THAT(msg, Contains("soil.conductivity"));
    CHECK_THAT(msg, Contains("-0.01"));
    CHECK_THAT(msg, Contains("(0, inf)"));
  }
  SECTION("Poisson's ratio out of range via lambda") {
    // λ = −6 MPa, G = 8.375 MPa: ν = λ/(2(λ + G)) = −1.26.
    const auto msg = parse_error("[soil]\nlambda = -6e6\n");
    CHECK_THAT(msg, Contains("bad.toml:2:"));
    CHECK_THAT(msg, Contains("soil.lambda"));
    CHECK_THAT(msg, Contains("-6000000"));
    CHECK_THAT(msg, Contains("Poisson"));
    CHECK_THAT(msg, Contains("(-1, 0.5)"));
  }
  SECTION("spacing does not divide the width") {
    const auto msg = parse_error("[geometry]\nwidth = 20.0\nspacing = 0.3\n");
    CHECK_THAT(msg, Contains("bad.toml:2:"));
    CHECK_THAT(msg, Contains("geometry.width"));
    CHECK_THAT(msg, Contains("20"));
    CHECK_THAT(msg, Contains("0.3"));
    CHECK_THAT(msg, Contains("whole multiple of geometry.spacing"));
  }
  SECTION("cfl above 0.5") {
    const auto msg = parse_error("[numerics]\ncfl = 0.6\n");
    CHECK_THAT(msg, Contains("numerics.cfl"));
    CHECK_THAT(msg, Contains("0.6"));
    CHECK_THAT(msg, Contains("(0, 0.5]"));
  }
  SECTION("profile time after end_time") {
    const auto msg = parse_error("[numerics]\nend_time = 5.0\n");
    CHECK_THAT(msg, Contains("output.profile_times[6]"));
    CHECK_THAT(msg, Contains("= 10"));
    CHECK_THAT(msg, Contains("[0, 5]"));
  }
  SECTION("profile times not sorted") {
    const auto msg = parse_error("[output]\nprofile_times = [0.1, 0.5, 0.2]\n");
    CHECK_THAT(msg, Contains("output.profile_times[2] = 0.2"));
    CHECK_THAT(msg, Contains("increasing"));
  }
  SECTION("negative threads") {
    const auto msg = parse_error("[numerics]\nthreads = -2\n");
    CHECK_THAT(msg, Contains("numerics.threads"));
    CHECK_THAT(msg, Contains("-2"));
  }
  SECTION("negative time step") {
    const auto msg = parse_error("[numerics]\ntime_step = -1e-4\n");
    CHECK_THAT(msg, Contains("numerics.time_step = -0.0001"));
    CHECK_THAT(msg, Contains("[0, inf)"));
  }
  SECTION("validate() on a struct, without a file") {
    ConsolidationScenario s;
    s.soil.porosity = 1.2;
    CHECK(validate_error(s) == "soil.porosity = 1.2 is outside the allowed range (0, 1)");
    try {
      validate(s);
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "soil.porosity");
    }
    s = ConsolidationScenario{};
    s.water.sound_speed = 0.0;
    CHECK_THAT(validate_error(s), Contains("water.sound_speed = 0 is outside the allowed range (0, inf)"));
    s = ConsolidationScenario{};
    s.geometry.height = 10.25;
    CHECK_THAT(validate_error(s), Contains("geometry.height = 10.25"));
  }
}

TEST_CASE("syntax errors report file line:column", "[scenario]") {
  const auto msg = parse_error("[soil]\nporosity = = 0.3\n");
  CHECK_THAT(msg, Contains("bad.toml:2:12"));
  CHECK_THAT(msg, Contains("syntax error"));
  const auto msg2 = parse_error("[geometry]\nwidth = 20.0\n[soil\n");
  CHECK_THAT(msg2, Contains("bad.toml:3:"));
}

TEST_CASE("unknown keys and tables are rejected with a suggestion", "[scenario]") {
  const auto msg = parse_error("[soil]\nporosity = 0.3\nporosty = 0.3\n");
  CHECK_THAT(msg, Contains("bad.toml:3:1"));
  CHECK_THAT(msg, Contains("unknown key 'soil.porosty' (did you mean 'soil.porosity'?)"));
  CHECK_THAT(parse_error("[soill]\nporosity = 0.3\n"), Contains("unknown table 'soill' (did you mean 'soil'?)"));
  CHECK_THAT(parse_error("[numerics]\ncfl_number = 0.2\n"),
             Contains("unknown key 'numerics.cfl_number' (did you mean 'numerics.cfl'?)"));
  CHECK_THAT(parse_error("porosity = 0.3\n"),
             Contains("unknown top-level key 'porosity' (did you mean 'soil.porosity'?)"));
  CHECK_THAT(parse_error("[soil.extra]\nx = 1\n"), Contains("unknown key 'soil.extra'"));
  CHECK_THAT(parse_error("soil = 3\n"), Contains("'soil' must be a table"));
}

TEST_CASE("wrong types are named", "[scenario]") {
  const auto msg = parse_error("[soil]\nporosity = \"0.33\"\n");
  CHECK_THAT(msg, Contains("bad.toml:2:12"));
  CHECK_THAT(msg, Contains("soil.porosity"));
  CHECK_THAT(msg, Contains("\"0.33\""));
  CHECK_THAT(msg, Contains("expected a number, got a string"));
  CHECK_THAT(parse_error("[numerics]\nthreads = 2.5\n"),
             Contains("numerics.threads = 2.5: expected an integer, got a float"));
  CHECK_THAT(parse_error("[output]\ndirectory = 3\n"),
             Contains("output.directory = 3: expected a string, got an integer"));
  CHECK_THAT(parse_error("[output]\nprofile_times = [0.1, \"x\"]\n"),
             Contains("output.profile_times[1] = \"x\": expected a number, got a string"));
  CHECK_THAT(parse_error("[output]\nprofile_times = 1.0\n"), Contains("expected an array of numbers, got a float"));
}

TEST_CASE("bad enum strings list the allowed values", "[scenario]") {
  const auto msg = parse_error("[numerics]\ndrag = \"implict\"\n");
  CHECK_THAT(msg, Contains("bad.toml:2:8"));
  CHECK_THAT(msg, Contains("numerics.drag = \"implict\""));
  CHECK_THAT(msg, Contains("\"implicit\", \"explicit\""));
  CHECK_THAT(msg, Contains("did you mean \"implicit\"?"));
  CHECK_THAT(parse_error("[walls]\nslip = \"no-slip\"\n"),
             Contains("walls.slip = \"no-slip\" is not one of the allowed values \"free\", \"none\""));
  CHECK_THAT(parse_error("[numerics]\ndiffusion_form = \"molteni\"\n"), Contains("\"antuono\", \"paper\""));
  CHECK_THAT(parse_error("[numerics]\ndrained_ghosts = \"totl\"\n"), Contains("\"auto\", \"effective\", \"total\""));
  CHECK_THAT(parse_error("[numerics]\ndrag = 1\n"), Contains("numerics.drag = 1: expected a string"));
}

TEST_CASE("reading files", "[scenario]") {
  CHECK_THROWS_WITH(sphmix::read_consolidation_scenario("/nonexistent/dir/scenario.toml"),
                    Contains("/nonexistent/dir/scenario.toml") && Contains("cannot open"));
  const auto file = std::filesystem::temp_directory_path() /
                    ("sphmix_test_scenario_bad_" +
                     std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".toml");
  {
    std::ofstream out(file);
    out << "[soil]\nporosity = 1.5\n";
  }
  CHECK_THROWS_AS(sphmix::read_consolidation_scenario(file), ScenarioError);
  CHECK_THROWS_WITH(sphmix::read_consolidation_scenario(file),
                    Contains(file.string() + ":2:12") && Contains("soil.porosity"));
  std::filesystem::remove(file);
}

TEST_CASE("the plate must start within reach of the layer", "[scenario]") {
  // Default spacing 0.5: the plate may start up to (not including) 0.25 m above the layer.
  ConsolidationScenario ok;
  ok.load.plate_gap = 0.2;
  CHECK_NOTHROW(validate(ok));
  const auto above = parse_error("[load]\nplate_gap = 0.25\n");
  CHECK_THAT(above, Contains("bad.toml:2:13"));
  CHECK_THAT(above, Contains("load.plate_gap = 0.25 puts the plate at y = 10.25, outside the allowed range [0, 0.25)"));
  // The range follows the spacing, and the message points at the spacing when the gap is not set.
  CHECK_THAT(parse_error("[load]\nplate_gap = -0.01\n"), Contains("outside the allowed range [0, 0.25)"));
  CHECK_THAT(parse_error("[geometry]\nspacing = 1.0\n[load]\nplate_gap = 0.6\n"),
             Contains("outside the allowed range [0, 0.5)"));
}

TEST_CASE("checkpoint interval: 0 (none) or positive", "[scenario]") {
  CHECK_THAT(parse_error("[output]\ncheckpoint_interval = -0.5\n"),
             Contains("output.checkpoint_interval = -0.5 is outside the allowed range [0, inf)"));
  ConsolidationScenario s;
  s.output.checkpoint_interval = 0.25;
  CHECK(parse_consolidation_scenario(to_toml(s), "rt.toml") == s);
}

TEST_CASE("toml++ sees only ASCII: non-ASCII text in strings and comments is kept, elsewhere refused", "[scenario]") {
  // toml++ 3.3 reaches undefined behaviour when it classifies most non-ASCII characters
  // (fuzz/fuzz_scenario.cpp found it); the reader hands it an ASCII transcription.
  const auto unit = parse_error("[geometry]\nwidth = 20 m\xC2\xB2\n");
  CHECK_THAT(unit,
             Contains("bad.toml:2:13: TOML syntax error: non-ASCII character U+00B2 outside a string or comment"));
  CHECK_THAT(parse_error("[geometry]\nwidth\xC2\xA7 = 20\n"), Contains("bad.toml:2:6:"));
  CHECK_THAT(parse_error("\xCC\xAA"), Contains("bad.toml:1:1: TOML syntax error: non-ASCII character U+032A"));
  CHECK_THAT(parse_error("\xFF[soil]\n"), Contains("byte 0xFF (not UTF-8 text)"));
  CHECK_THAT(parse_error("[output]\ndirectory = \"\xC3\"\n"), Contains("bad.toml:2:14:") && Contains("byte 0xC3"));
  CHECK_THAT(parse_error("[output]\ndirectory = 'ab\xC3\xA9\n"),
             Contains("bad.toml:2:16:") && Contains("unterminated"));
  CHECK_THAT(parse_error("[output]\ndirectory = \"\\\xC3\xA9\"\n"), Contains("bad.toml:2:") && Contains("escape"));
  // Kept where TOML allows it: comments, basic, literal and multi-line strings, with the value
  // exactly as written (literal strings keep backslashes and quotes).
  auto directory = [](const std::string& text) {
    return parse_consolidation_scenario(text, "ok.toml").output.directory;
  };
  const std::string word = "r\xC3\xA9sultats \xCE\x94t \xF0\x9F\x8C\x8A";  // résultats Δt 🌊
  CHECK(directory("# \xC2\xA7 comment \xC2\xB2\n[output] # \xCE\x94\ndirectory = \"" + word + "\"\n") == word);
  CHECK(directory("[output]\ndirectory = '" + word + "'\n") == word);
  CHECK(directory("[output]\ndirectory = 'C:\\d \"" + word + "\"'\n") == "C:\\d \"" + word + "\"");
  CHECK(directory("[output]\ndirectory = \"\"\"" + word + "\"\"\"\n") == word);
  CHECK(directory("[output]\ndirectory = \'\'\'\n" + word + "\'\'\'\'\'\n") == word + "\'\'");
  CHECK(directory("[output]\ndirectory = \"\"\"a\\\n  \xC2\xA7\"\"\"\n") == "a\xC2\xA7");  // toml++ issue #190
  ConsolidationScenario s;
  s.output.directory = word;
  CHECK(parse_consolidation_scenario(to_toml(s), "rt.toml") == s);
}

TEST_CASE("scenario_key_location points into the file", "[scenario]") {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("sphmix_scenario_loc_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "s.toml";
  std::ofstream(file) << "[numerics]\n\ntime_step = 0.5\n";
  CHECK(sphmix::scenario_key_location(file, "numerics.time_step") == file.string() + ":3:13");
  CHECK(sphmix::scenario_key_location(file, "numerics.cfl") == file.string());
  std::filesystem::remove_all(dir);
}
