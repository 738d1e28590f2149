#pragma once
/// \file
/// Text helpers shared by the sphmix writers: numbers in their shortest exact form and XML
/// attribute escaping. Internal (sphmix::detail); the public writers are in csv.hpp and vtu.hpp.

#include <charconv>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace sphmix::detail {

/// Formats one number at a time into an internal buffer.
///
/// Floating-point values use std::to_chars without a precision: the shortest text that reads
/// back to exactly the same value. That is full precision (a checkpoint-quality round trip)
/// without the noise digits %.17g prints for values such as 0.1. Non-finite values come out as
/// "nan", "inf" or "-inf".
class NumberFormatter {
 public:
  /// The text of v, valid until the next call.
  template <class V>
  [[nodiscard]] std::string_view operator()(V v) {
    if constexpr (std::is_same_v<V, bool>) {
      return v ? std::string_view("1") : std::string_view("0");
    } else if constexpr (std::is_enum_v<V>) {
      return (*this)(static_cast<std::underlying_type_t<V>>(v));
    } else if constexpr (std::is_same_v<V, char> || std::is_same_v<V, signed char> ||
                         std::is_same_v<V, unsigned char>) {
      // Character types would otherwise be ambiguous between text and number; they are numbers here.
      return (*this)(static_cast<int>(v));
    } else {
      static_assert(std::is_arithmetic_v<V>, "NumberFormatter formats arithmetic values only");
      const std::to_chars_result r = std::to_chars(buf_, buf_ + sizeof(buf_), v);
      if (r.ec != std::errc()) {
        // Cannot happen with this buffer size (the longest long double is ~30 characters).
        throw std::logic_error("sphmix: number does not fit the formatting buffer");
      }
      return std::string_view(buf_, static_cast<std::size_t>(r.ptr - buf_));
    }
  }

 private:
  char buf_[64];
};

/// Appends the shortest exact text of v to out.
template <class V>
void append_number(std::string& out, V v) {
  NumberFormatter fmt;
  out += fmt(v);
}

/// s with the five XML special characters replaced by entities, safe inside a quoted attribute
/// (field labels and file names are user-supplied and may contain any of them).
inline std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
        break;
    }
  }
  return out;
}

/// Writes into a std::string through the same `write(std::string_view)` interface as
/// AtomicFile, so that one generator serves both the file writers and the in-memory formatters.
struct StringSink {
  std::string& out;
  void write(std::string_view s) { out += s; }
};

}  // namespace sphmix::detail
