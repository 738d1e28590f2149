// The text helpers of the scenario files (scenario/toml_text.hpp): numbers that read back to
// the same double, TOML literals that toml++ reads back to the same value, the nearest key for
// a misspelt one, and the ASCII pre-pass, which must keep every string's value and every line
// number, and refuse non-ASCII text where TOML allows none.
#include <sphmix/scenario/toml_text.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace sphmix;
using namespace sphmix::detail::scenario;

namespace {

toml::table parse(const std::string& text) {
  const std::string_view source = "test.toml";
#if TOML_EXCEPTIONS
  try {
    return toml::parse(std::string_view(text), source);
  } catch (const toml::parse_error& e) {
    FAIL("toml++ refused the text: " << e.description() << "\n" << text);
  }
  return {};
#else
  toml::parse_result r = toml::parse(std::string_view(text), source);
  if (!r) FAIL("toml++ refused the text: " << r.error().description() << "\n" << text);
  return std::move(r).table();
#endif
}

bool ascii_only(const std::string& s) {
  for (const char c : s)
    if (static_cast<unsigned char>(c) >= 0x80) return false;
  return true;
}

}  // namespace

TEST_CASE("format_number reads back to the same double", "[scenario][text]") {
  std::mt19937_64 rng(17);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    double v = 0;
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = format_number(v);
    const double back = std::strtod(s.c_str(), nullptr);
    REQUIRE(std::memcmp(&back, &v, sizeof v) == 0);
    ++checked;
  }
  REQUIRE(checked > 19000);
  // Plain decimals for everyday magnitudes, exponents beyond them; the shortest such text.
  CHECK(format_number(0.1) == "0.1");
  CHECK(format_number(6e6) == "6000000");
  CHECK(format_number(1e-9) == "1e-09");
  CHECK(format_number(-0.0) == "-0");
  CHECK(format_number(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(format_number(-std::numeric_limits<double>::infinity()) == "-inf");
  CHECK(format_number(std::numeric_limits<double>::quiet_NaN()) == "nan");
}

TEST_CASE("toml_float is a TOML float that toml++ reads back to the same value", "[scenario][text]") {
  const std::array<double, 9> values{0.0, 3.0, -15000.0, 0.1, 1e-9, 2.5e300, 6e6, 1e15, 123456789.0};
  for (const double v : values) {
    const toml::table t = parse("x = " + toml_float(v) + "\n");
    const auto* f = t["x"].as_floating_point();
    REQUIRE(f != nullptr);  // a float, not an integer
    REQUIRE(f->get() == v);
  }
  const toml::table t = parse("a = " + toml_float(std::numeric_limits<double>::infinity()) +
                              "\nb = " + toml_float(std::numeric_limits<double>::quiet_NaN()) + "\n");
  REQUIRE(t["a"].as_floating_point()->get() == std::numeric_limits<double>::infinity());
  REQUIRE(std::isnan(t["b"].as_floating_point()->get()));
}

TEST_CASE("toml_string is a TOML string that toml++ reads back to the same text", "[scenario][text]") {
  std::string every_control;
  for (int c = 1; c < 0x20; ++c) every_control += static_cast<char>(c);
  every_control += '\x7f';
  const std::vector<std::string> texts{
      "", "out/run 1", "quote \" and backslash \\", every_control, "tab\tnew\nline", "caf\xC3\xA9 \xE2\x82\xAC"};
  for (const std::string& s : texts) {
    const std::string lit = toml_string(s);
    const toml::table t = parse("x = " + lit + "\n");
    REQUIRE(t["x"].as_string() != nullptr);
    REQUIRE(t["x"].as_string()->get() == s);
    // One line whatever the text: control characters are escaped.
    REQUIRE(lit.find('\n') == std::string::npos);
  }
}

TEST_CASE("nearest picks the candidate fewest edits away", "[scenario][text]") {
  CHECK(levenshtein("kitten", "sitting") == 3);
  CHECK(levenshtein("", "abc") == 3);
  CHECK(levenshtein("spacing", "spacing") == 0);
  const std::array<std::string_view, 4> keys{"width", "height", "spacing", "smoothing_ratio"};
  CHECK(nearest("hieght", keys) == "height");
  CHECK(nearest("spcing", keys) == "spacing");
  CHECK(nearest("smoothing_rati", keys) == "smoothing_ratio");
  CHECK(nearest("widht", keys) == "width");
}

TEST_CASE("node_text, type_name and location describe a node for messages", "[scenario][text]") {
  const toml::table t = parse("[soil]\nporosity = 1.5\nname = \"a\\\"b\"\nn = 3\nlist = [1, 2]\n");
  const toml::node& n = *t["soil"]["porosity"].node();
  CHECK(node_text(n) == "1.5");
  CHECK(type_name(n) == "a float");
  CHECK(location("scenario.toml", n.source()) == "scenario.toml:2:12");
  CHECK(node_text(*t["soil"]["name"].node()) == "\"a\\\"b\"");
  CHECK(type_name(*t["soil"]["n"].node()) == "an integer");
  CHECK(node_text(*t["soil"]["list"].node()) == "[...]");
  CHECK(type_name(*t["soil"].node()) == "a table");
}

TEST_CASE("ascii_toml keeps every value and line and makes the text ASCII", "[scenario][text]") {
  // Strings of each kind holding non-ASCII characters (2-, 3- and 4-byte UTF-8), a comment
  // holding some, and keys after them whose line numbers must not move.
  const std::string e_acute = "\xC3\xA9", euro = "\xE2\x82\xAC", grin = "\xF0\x9F\x98\x80";
  const std::string text = "# caf" + e_acute + " comment " + euro + "\n" +        // line 1
                           "basic = \"caf" + e_acute + " " + grin + "\"\n" +      // line 2
                           "literal = 'C:\\dir\\" + euro + " \"q\"'\n" +          // line 3
                           "ml_basic = \"\"\"\nline " + grin + "\nend\"\"\"\n" +  // lines 4-6
                           "ml_literal = '''\n" + e_acute + "\\n'''\n" +          // lines 7-8
                           "after = 1\n";                                         // line 9
  const std::string ascii = ascii_toml(text, "s.toml");
  REQUIRE(ascii_only(ascii));
  const toml::table t = parse(ascii);
  CHECK(t["basic"].as_string()->get() == "caf" + e_acute + " " + grin);
  CHECK(t["literal"].as_string()->get() == "C:\\dir\\" + euro + " \"q\"");
  CHECK(t["ml_basic"].as_string()->get() == "line " + grin + "\nend");
  CHECK(t["ml_literal"].as_string()->get() == e_acute + "\\n");
  REQUIRE(t["after"].node() != nullptr);
  CHECK(t["after"].node()->source().begin.line == 9);
  // Pure ASCII input is left as it is.
  const std::string plain = "[soil]\nporosity = 0.33 # n\nname = 'a\\b'\n";
  CHECK(ascii_toml(plain, "s.toml") == plain);
}

TEST_CASE("ascii_toml refuses non-ASCII text outside strings and comments, naming where", "[scenario][text]") {
  auto message = [](const std::string& text) {
    try {
      (void)ascii_toml(text, "bad.toml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A key with a non-ASCII letter: line 2, column 2.
  const std::string key = message("a = 1\nb\xC3\xA9 = 2\n");
  CHECK(key.find("bad.toml:2:2") != std::string::npos);
  CHECK(key.find("U+00E9") != std::string::npos);
  // A byte that is not UTF-8, inside a string.
  const std::string byte = message("x = \"ab\xFF\"\n");
  CHECK(byte.find("bad.toml:1:8") != std::string::npos);
  CHECK(byte.find("0xFF") != std::string::npos);
  // An overlong encoding of '/' and a UTF-16 surrogate are not UTF-8 either.
  CHECK(message("x = \"\xC0\xAF\"\n").find("not UTF-8") != std::string::npos);
  CHECK(message("x = \"\xED\xA0\x80\"\n").find("not UTF-8") != std::string::npos);
}
