// libFuzzer target: the consolidation scenario reader on arbitrary bytes.
//
// Contract under test: parse_consolidation_scenario either returns a validated scenario or
// throws ScenarioError. Any other exception (uncaught: libFuzzer reports it), a crash, a hang,
// or a sanitizer report is a bug. A scenario it accepts must also survive the round trip
// through to_toml (parse(to_toml(s)) == s) and the checkpoint fingerprint helpers.
//
// Built by scripts/fuzz.sh with clang-14 -fsanitize=fuzzer,address,undefined; toml++ is
// compiled header-only into the target so that its parser is instrumented too.
#include <sphmix/scenario/consolidation.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  sphmix::ConsolidationScenario s;
  try {
    s = sphmix::parse_consolidation_scenario(text, "fuzz.toml");
  } catch (const sphmix::ScenarioError& e) {
    // The message must name where: the source name always leads it.
    if (std::string_view(e.what()).substr(0, 9) != "fuzz.toml") {
      std::fprintf(stderr, "ScenarioError without the source name: %s\n", e.what());
      std::abort();
    }
    return 0;
  }
  const std::string again = sphmix::to_toml(s);
  const sphmix::ConsolidationScenario t = sphmix::parse_consolidation_scenario(again, "round-trip.toml");
  if (!(t == s)) {
    std::fprintf(stderr, "to_toml round trip changed the scenario:\n%s\n", again.c_str());
    std::abort();
  }
  const std::string fp = sphmix::results_fingerprint_text(s);
  if (!sphmix::fingerprint_difference(fp, sphmix::results_fingerprint_text(t)).empty()) std::abort();
  return 0;
}
