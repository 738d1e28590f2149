#pragma once
/// \file
/// Text helpers of the TOML scenario readers and writers: the shortest decimal that reads back
/// to the same double, TOML float and string literals, the nearest known key for a misspelt
/// one, a node's type and value for messages, file:line:column locations, and the ASCII
/// pre-pass that keeps toml++ 3.3 away from its undefined behaviour on non-ASCII input.
///
/// Requires toml++ (v3, <toml++/toml.h>), as scenario/consolidation.hpp does.

#include <sphmix/scenario/error.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace sphmix::detail::scenario {

/// Shortest decimal text that reads back to the same double.
inline std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Plain decimals for everyday magnitudes (0.0001, 6000000), exponents beyond them (1e-09).
  const double a = std::abs(v);
  const auto fmt = (a == 0.0 || (a >= 1e-5 && a < 1e15)) ? std::chars_format::fixed : std::chars_format::scientific;
  std::array<char, 512> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, fmt);
  return std::string(buf.data(), res.ptr);
}

/// A TOML float literal for v (always has a '.', an exponent, or is inf/nan).
inline std::string toml_float(double v) {
  std::string s = format_number(v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

inline std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          static constexpr char hex[] = "0123456789ABCDEF";
          out += "\\u00";
          out += hex[u >> 4];
          out += hex[u & 0xf];
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

inline std::size_t levenshtein(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

template <class Range>
std::string nearest(std::string_view word, const Range& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = levenshtein(word, c);
    if (d < best_d) {
      best_d = d;
      best = std::string(c);
    }
  }
  return best;
}

inline std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

/// The node's value as TOML text (for messages).
inline std::string node_text(const toml::node& n) {
  if (const auto* s = n.as_string()) return toml_string(s->get());
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return format_number(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (n.is_table()) return "{...}";
  if (n.is_array()) return "[...]";
  std::ostringstream os;
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

/// "source:line:column" of a region, or the source alone where toml++ has no position.
inline std::string location(std::string_view source, const toml::source_region& r) {
  // Appended piece by piece: g++ 12 warns (-Wrestrict, a false positive) about ":" + a
  // temporary string once this is inlined into some callers.
  std::string s(source);
  if (r.begin.line > 0) {
    s += ':';
    s += std::to_string(r.begin.line);
    s += ':';
    s += std::to_string(r.begin.column);
  }
  return s;
}

/// The TOML text with every non-ASCII character made ASCII, so that toml++ never classifies a
/// non-ASCII code point: toml++ 3.3 (Debian 12's) reaches TOML_UNREACHABLE (undefined
/// behaviour) in is_non_ascii_horizontal_whitespace for most of them wherever whitespace may
/// stand, and its parser asks in places that depend on its own state (toml++ issues #190,
/// #295; found by fuzz/fuzz_scenario.cpp). Pure ASCII input cannot reach that code.
///  - in a basic string (also multi-line) a character becomes its \u or \U escape: the same
///    string value;
///  - a literal string that holds one becomes the equivalent basic string (backslashes and
///    quotes escaped): the same value;
///  - in a comment it becomes '?' (comments are ignored);
///  - anywhere else, or as a byte that is not UTF-8, it is refused with file:line:column: TOML
///    allows non-ASCII characters only in strings and comments, so that input is invalid anyway.
/// Line numbers are kept; columns after a rewritten string on the same line shift in toml++'s
/// messages. For invalid TOML this scanner may place strings differently from toml++; its
/// output is ASCII all the same, so toml++ then reports a syntax error, safely.
inline std::string ascii_toml(std::string_view text, std::string_view source) {
  enum class In { code, comment, basic, ml_basic };
  In in = In::code;
  std::size_t line = 1, column = 1;
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  // The code point starting at text[i] and its length in bytes (0: not well-formed UTF-8).
  auto decode = [&](std::size_t i, std::uint32_t& cp) -> std::size_t {
    const auto b0 = static_cast<unsigned char>(text[i]);
    if (b0 < 0x80) {
      cp = b0;
      return 1;
    }
    const std::size_t len = b0 >= 0xF8 ? 0 : b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC2 ? 2 : 0;
    if (len == 0 || i + len > text.size()) return 0;
    cp = b0 & (0x7FU >> len);
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      if ((b & 0xC0) != 0x80) return 0;
      cp = (cp << 6) | (b & 0x3FU);
    }
    const std::uint32_t min = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;  // overlong, surrogate
    return len;
  };
  auto fail = [&](std::size_t i, const std::string& where) {
    std::uint32_t cp = 0;
    std::array<char, 24> what{};
    if (decode(i, cp) > 0) {
      std::snprintf(what.data(), what.size(), "character U+%04X", static_cast<unsigned>(cp));
    } else {
      std::snprintf(what.data(), what.size(), "byte 0x%02X",
                    static_cast<unsigned>(static_cast<unsigned char>(text[i])));
    }
    throw ScenarioError(std::string(source) + ":" + std::to_string(line) + ":" + std::to_string(column) +
                        ": TOML syntax error: non-ASCII " + what.data() + " " + where);
  };
  auto escape = [&](std::uint32_t cp) {
    std::array<char, 16> e{};
    std::snprintf(e.data(), e.size(), cp > 0xFFFF ? "\\U%08X" : "\\u%04X", static_cast<unsigned>(cp));
    out += e.data();
  };
  auto starts = [&](std::size_t i, std::string_view s) { return text.substr(i, s.size()) == s; };
  // Copies one character (all its bytes) at i, advancing i past it and the line/column count.
  auto step = [&](std::size_t& i, std::size_t len) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += len;
  };
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    std::uint32_t cp = 0;
    const std::size_t len = decode(i, cp);
    if (len == 0) fail(i, "(not UTF-8 text)");
    if (cp >= 0x80 && in == In::code) fail(i, "outside a string or comment (TOML allows them only there)");
    switch (in) {
      case In::code:
        if (c == '#') {
          in = In::comment;
        } else if (starts(i, "\"\"\"")) {
          out += "\"\"";
          step(i, 1);
          step(i, 1);
          in = In::ml_basic;
        } else if (c == '"') {
          in = In::basic;
        } else if (c == '\'') {
          // A literal string ('...' or '''...'''): verbatim when ASCII, else as a basic string.
          const bool ml = starts(i, "'''");
          const std::size_t open = ml ? 3 : 1;
          std::size_t end = i + open;  // index of the closing quote(s)
          std::size_t first_non_ascii = text.size();
          while (end < text.size() && !(ml ? starts(end, "'''") : (text[end] == '\'' || text[end] == '\n'))) {
            if (static_cast<unsigned char>(text[end]) >= 0x80 && first_non_ascii == text.size()) first_non_ascii = end;
            ++end;
          }
          const bool terminated = ml ? end < text.size() : end < text.size() && text[end] == '\'';
          std::size_t close = end;  // closing run: up to two extra quotes belong to a '''string
          if (terminated) {
            close = end + (ml ? 3 : 1);
            for (int k = 0; ml && k < 2 && close < text.size() && text[close] == '\''; ++k) ++close;
          }
          const std::size_t content_end = ml && terminated ? close - 3 : end;
          if (first_non_ascii == text.size()) {
            while (i < close) step(i, (out += text[i], 1));  // ASCII: verbatim
            continue;
          }
          if (!terminated) {
            while (i < first_non_ascii) step(i, 1);  // for the column of the message
            fail(i, "in an unterminated literal string");
          }
          out += ml ? "\"\"\"" : "\"";
          for (int k = 0; k < int(open); ++k) step(i, 1);
          while (i < content_end) {
            std::uint32_t q = 0;
            const std::size_t n = decode(i, q);
            if (n == 0) fail(i, "(not UTF-8 text)");
            if (q >= 0x80) {
              escape(q);
            } else if (text[i] == '\\' || text[i] == '"') {
              out += '\\';
              out += text[i];
            } else {
              out += text[i];
            }
            step(i, n);
          }
          out += ml ? "\"\"\"" : "\"";
          while (i < close) step(i, 1);
          continue;
        }
        break;
      case In::comment:
        if (c == '\n') in = In::code;
        if (cp >= 0x80) {
          out += '?';  // one character for one: columns stay
          step(i, len);
          continue;
        }
        break;
      case In::basic:
      case In::ml_basic:
        if (cp >= 0x80) {
          escape(cp);
          step(i, len);
          continue;
        }
        if (c == '\\' && i + 1 < text.size()) {
          out += c;
          step(i, 1);
          std::uint32_t next = 0;
          const std::size_t n = decode(i, next);
          if (n == 0) fail(i, "(not UTF-8 text)");
          if (next >= 0x80) {
            out += '?';  // "\é" is no escape sequence: still invalid, as ASCII
            step(i, n);
            continue;
          }
          if (in == In::basic && text[i] == '\n') {
            in = In::code;  // unterminated: toml++ reports it
          }
          out += text[i];
          step(i, 1);
          continue;
        }
        if (in == In::basic && (c == '"' || c == '\n')) {
          in = In::code;
        } else if (in == In::ml_basic && starts(i, "\"\"\"")) {
          in = In::code;
          out += "\"\"";
          step(i, 1);
          step(i, 1);
          for (int k = 0; k < 2 && i + 1 < text.size() && text[i + 1] == '"'; ++k) {
            out += '"';
            step(i, 1);
          }
        }
        break;
    }
    out += c;
    step(i, 1);
  }
  return out;
}

}  // namespace sphmix::detail::scenario
