#pragma once
/// \file
/// The checkpoint file: named binary sections in one file, written atomically and verified
/// in full when read (CheckpointWriter, CheckpointReader). What a mixture run stores in it is
/// io/checkpoint.hpp.
///
/// File layout (native byte order, which the header records; all integers unsigned):
///
///   offset  size  field
///        0     8  magic "SPHMXCKP"
///        8     4  format version (checkpoint_format_version)
///       12     4  byte-order mark 0x01020304 as written by the writing machine
///       16     4  dimension (2 or 3)
///       20     4  scalar size in bytes (8 for double)
///       24     8  scenario hash (the caller's fingerprint of its inputs)
///       32     8  soil particle count (owned)
///       40     8  water particle count (owned)
///       48     8  number of sections
///       56     8  payload size P in bytes
///       64     P  sections, each: u32 name length, name, u64 data length, data
///     64+P     8  checksum: FNV-1a 64 of bytes [0, 64+P)
///
/// A section is a named byte string: an array of numbers (each element's scalar components in
/// Eigen's storage order, raw bits, so NaN payloads and signed zeros survive), a single number,
/// or text. CheckpointReader checks, in this order, that the file is long enough for a header,
/// the magic, the version, the byte order, the length against the payload size, the checksum,
/// then the dimension, scalar size and scenario hash against what the caller expects; each
/// failure throws CheckpointError naming the file and what is wrong.

#include <sphmix/io/atomic_file.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace sphmix {

/// A checkpoint that cannot be written or read, or does not belong to this run.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t checkpoint_format_version = 1;
inline constexpr std::array<char, 8> checkpoint_magic{'S', 'P', 'H', 'M', 'X', 'C', 'K', 'P'};
inline constexpr std::size_t checkpoint_header_size = 64;

/// FNV-1a, 64 bit, over `bytes`, continuing from `h`: a fast non-cryptographic checksum that
/// detects every single-byte change and, with overwhelming probability, truncation noise.
inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 14695981039346656037ULL) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

/// What a checkpoint says about itself; the reader compares dimension, scalar size and
/// scenario hash with the expected values.
struct CheckpointHeader {
  std::uint32_t version = checkpoint_format_version;
  std::uint32_t dimension = 0;
  std::uint32_t scalar_size = 0;
  std::uint64_t scenario_hash = 0;
  std::uint64_t soil_count = 0;
  std::uint64_t water_count = 0;
  std::uint64_t sections = 0;
  std::uint64_t payload_size = 0;
};

namespace detail::checkpoint {

inline constexpr std::uint32_t byte_order_mark = 0x01020304U;

template <class V>
concept Arithmetic = std::is_arithmetic_v<V>;

/// Eigen fixed-size matrices and vectors: stored as their coefficients.
template <class V>
concept FixedMatrix = requires(const V& v) {
  typename V::Scalar;
  { V::SizeAtCompileTime } -> std::convertible_to<int>;
  v.data();
} && (V::SizeAtCompileTime > 0) && std::is_arithmetic_v<typename V::Scalar>;

template <class V>
concept Storable = Arithmetic<V> || FixedMatrix<V>;

template <Storable V>
constexpr std::size_t element_bytes() {
  if constexpr (Arithmetic<V>) {
    return sizeof(V);
  } else {
    return sizeof(typename V::Scalar) * static_cast<std::size_t>(V::SizeAtCompileTime);
  }
}

template <Storable V>
void append_element(std::string& out, const V& v) {
  if constexpr (Arithmetic<V>) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(V));
  } else {
    out.append(reinterpret_cast<const char*>(v.data()), element_bytes<V>());
  }
}

template <Storable V>
void read_element(const char* p, V& v) {
  if constexpr (Arithmetic<V>) {
    std::memcpy(&v, p, sizeof(V));
  } else {
    std::memcpy(v.data(), p, element_bytes<V>());
  }
}

template <class U>
void append_raw(std::string& out, U v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(U));
}

template <class U>
U read_raw(std::string_view bytes, std::size_t offset) {
  U v;
  std::memcpy(&v, bytes.data() + offset, sizeof(U));
  return v;
}

inline std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << "0x" << std::hex << v;
  return os.str();
}

}  // namespace detail::checkpoint

/// Collects named sections and writes them as one checkpoint file.
class CheckpointWriter {
 public:
  /// `header`'s dimension, scalar size, scenario hash and counts are written as given (the
  /// version, section count and payload size are filled in).
  explicit CheckpointWriter(CheckpointHeader header) : header_(header) {}

  /// Adds a section of raw bytes. Throws std::logic_error if the name is already used.
  void put_bytes(std::string_view name, std::string_view bytes) {
    if (!names_.insert(std::string(name)).second) {
      throw std::logic_error("sphmix: checkpoint section '" + std::string(name) + "' written twice");
    }
    detail::checkpoint::append_raw<std::uint32_t>(payload_, static_cast<std::uint32_t>(name.size()));
    payload_.append(name);
    detail::checkpoint::append_raw<std::uint64_t>(payload_, bytes.size());
    payload_.append(bytes);
    ++header_.sections;
  }
  void put_text(std::string_view name, std::string_view text) { put_bytes(name, text); }

  /// One number.
  template <detail::checkpoint::Storable V>
  void put(std::string_view name, const V& value) {
    std::string bytes;
    detail::checkpoint::append_element(bytes, value);
    put_bytes(name, bytes);
  }

  /// The first `count` elements of `values` (all of them by default).
  template <detail::checkpoint::Storable V, class A>
  void put_array(std::string_view name, const std::vector<V, A>& values, std::size_t count = std::size_t(-1)) {
    count = std::min(count, values.size());
    std::string bytes;
    bytes.reserve(count * detail::checkpoint::element_bytes<V>());
    for (std::size_t k = 0; k < count; ++k) detail::checkpoint::append_element(bytes, values[k]);
    put_bytes(name, bytes);
  }

  /// The whole file: header, payload, checksum.
  [[nodiscard]] std::string bytes() const {
    using detail::checkpoint::append_raw;
    std::string out;
    out.reserve(checkpoint_header_size + payload_.size() + 8);
    out.append(checkpoint_magic.data(), checkpoint_magic.size());
    append_raw<std::uint32_t>(out, checkpoint_format_version);
    append_raw<std::uint32_t>(out, detail::checkpoint::byte_order_mark);
    append_raw<std::uint32_t>(out, header_.dimension);
    append_raw<std::uint32_t>(out, header_.scalar_size);
    append_raw<std::uint64_t>(out, header_.scenario_hash);
    append_raw<std::uint64_t>(out, header_.soil_count);
    append_raw<std::uint64_t>(out, header_.water_count);
    append_raw<std::uint64_t>(out, header_.sections);
    append_raw<std::uint64_t>(out, payload_.size());
    out += payload_;
    append_raw<std::uint64_t>(out, fnv1a64(out));
    return out;
  }

  /// Writes the file atomically (temporary name, fsync, rename; see AtomicFile): a crash while
  /// writing leaves the previous checkpoint in place.
  void write(const std::filesystem::path& path) const { write_file_atomically(path, bytes()); }

 private:
  CheckpointHeader header_;
  std::string payload_;
  std::set<std::string> names_;
};

/// A checkpoint read and verified in full; sections are looked up by name.
class CheckpointReader {
 public:
  /// What the caller requires of the file. A zero dimension or scalar size is not checked.
  struct Expect {
    std::uint32_t dimension = 0;
    std::uint32_t scalar_size = 0;
    std::uint64_t scenario_hash = 0;
    bool check_scenario_hash = true;
  };

  /// Reads and verifies `path`. Throws CheckpointError "<path>: <what is wrong>".
  static CheckpointReader open(const std::filesystem::path& path, const Expect& expect) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CheckpointError(path.string() + ": cannot open the checkpoint file");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw CheckpointError(path.string() + ": error reading the checkpoint file");
    return CheckpointReader(std::move(bytes), path.string(), expect);
  }

  /// Verifies an in-memory checkpoint; `source` names it in messages.
  CheckpointReader(std::string bytes, std::string source, const Expect& expect)
      : bytes_(std::move(bytes)), source_(std::move(source)) {
    verify(expect);
    index_sections();
  }

  [[nodiscard]] const CheckpointHeader& header() const noexcept { return header_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] bool has(std::string_view name) const { return sections_.count(std::string(name)) != 0; }

  /// The bytes of section `name`; throws CheckpointError if it is missing.
  [[nodiscard]] std::string_view bytes(std::string_view name) const {
    const auto it = sections_.find(std::string(name));
    if (it == sections_.end()) fail("section '" + std::string(name) + "' is missing");
    return it->second;
  }
  [[nodiscard]] std::string text(std::string_view name) const { return std::string(bytes(name)); }

  /// One number; throws unless the section holds exactly one element of this type.
  template <detail::checkpoint::Storable V>
  [[nodiscard]] V get(std::string_view name) const {
    const std::string_view b = bytes(name);
    constexpr std::size_t size = detail::checkpoint::element_bytes<V>();
    if (b.size() != size) {
      fail("section '" + std::string(name) + "' has " + std::to_string(b.size()) + " bytes, expected " +
           std::to_string(size));
    }
    V v;
    detail::checkpoint::read_element(b.data(), v);
    return v;
  }

  /// An array; throws unless the section's size is a multiple of the element size and, when
  /// `count` is given, holds exactly `count` elements.
  template <detail::checkpoint::Storable V>
  [[nodiscard]] std::vector<V> get_array(std::string_view name, std::size_t count = std::size_t(-1)) const {
    const std::string_view b = bytes(name);
    constexpr std::size_t size = detail::checkpoint::element_bytes<V>();
    if (b.size() % size != 0 || (count != std::size_t(-1) && b.size() != count * size)) {
      fail("section '" + std::string(name) + "' has " + std::to_string(b.size()) + " bytes, expected " +
           (count != std::size_t(-1) ? std::to_string(count) + " x " : std::string("a multiple of ")) +
           std::to_string(size));
    }
    std::vector<V> out(b.size() / size);
    for (std::size_t k = 0; k < out.size(); ++k) detail::checkpoint::read_element(b.data() + k * size, out[k]);
    return out;
  }

  /// Throws CheckpointError "<source>: <what>".
  [[noreturn]] void fail(const std::string& what) const { throw CheckpointError(source_ + ": " + what); }

 private:
  void verify(const Expect& expect) {
    using detail::checkpoint::hex;
    using detail::checkpoint::read_raw;
    const std::string_view b = bytes_;
    if (b.size() < checkpoint_header_size + 8) {
      fail("truncated: " + std::to_string(b.size()) + " bytes, shorter than the " +
           std::to_string(checkpoint_header_size + 8) + "-byte header and checksum");
    }
    if (!std::equal(checkpoint_magic.begin(), checkpoint_magic.end(), b.begin())) {
      fail("not a sphmix checkpoint (the file does not start with \"SPHMXCKP\")");
    }
    header_.version = read_raw<std::uint32_t>(b, 8);
    if (header_.version != checkpoint_format_version) {
      fail("checkpoint format version " + std::to_string(header_.version) + ", this program reads version " +
           std::to_string(checkpoint_format_version));
    }
    if (read_raw<std::uint32_t>(b, 12) != detail::checkpoint::byte_order_mark) {
      fail("written on a machine of the other byte order");
    }
    header_.dimension = read_raw<std::uint32_t>(b, 16);
    header_.scalar_size = read_raw<std::uint32_t>(b, 20);
    header_.scenario_hash = read_raw<std::uint64_t>(b, 24);
    header_.soil_count = read_raw<std::uint64_t>(b, 32);
    header_.water_count = read_raw<std::uint64_t>(b, 40);
    header_.sections = read_raw<std::uint64_t>(b, 48);
    header_.payload_size = read_raw<std::uint64_t>(b, 56);
    const std::uint64_t available = b.size() - checkpoint_header_size - 8;
    if (header_.payload_size != available) {
      const std::uint64_t p = header_.payload_size;
      const std::uint64_t fixed = checkpoint_header_size + 8;
      // A corrupted size could overflow header + payload + checksum: say so instead.
      const std::string expected = p > std::uint64_t(-1) - fixed
                                       ? "an impossible payload size " + std::to_string(p)
                                       : std::to_string(p + fixed) + " bytes (" + std::to_string(p) + "-byte payload)";
      fail(std::string(p > available ? "truncated" : "wrong length") + ": the file has " + std::to_string(b.size()) +
           " bytes, its header announces " + expected);
    }
    const std::size_t end = checkpoint_header_size + static_cast<std::size_t>(header_.payload_size);
    const std::uint64_t stored = read_raw<std::uint64_t>(b, end);
    const std::uint64_t computed = fnv1a64(b.substr(0, end));
    if (stored != computed) {
      fail("checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) + "): the file is corrupted");
    }
    if (expect.dimension != 0 && header_.dimension != expect.dimension) {
      fail("written for dimension " + std::to_string(header_.dimension) + ", this run has dimension " +
           std::to_string(expect.dimension));
    }
    if (expect.scalar_size != 0 && header_.scalar_size != expect.scalar_size) {
      fail("written with " + std::to_string(header_.scalar_size) + "-byte scalars, this run uses " +
           std::to_string(expect.scalar_size) + "-byte scalars");
    }
    if (expect.check_scenario_hash && header_.scenario_hash != expect.scenario_hash) {
      fail("written for a different scenario (scenario hash " + hex(header_.scenario_hash) + ", this run's is " +
           hex(expect.scenario_hash) + ")");
    }
  }

  void index_sections() {
    using detail::checkpoint::read_raw;
    const std::string_view b = bytes_;
    const std::size_t end = checkpoint_header_size + static_cast<std::size_t>(header_.payload_size);
    std::size_t at = checkpoint_header_size;
    for (std::uint64_t k = 0; k < header_.sections; ++k) {
      if (end - at < 4) fail("malformed: section " + std::to_string(k) + " runs past the payload");
      const auto name_size = read_raw<std::uint32_t>(b, at);
      at += 4;
      if (end - at < std::uint64_t(name_size) + 8)
        fail("malformed: section " + std::to_string(k) + " runs past the payload");
      std::string name(b.substr(at, name_size));
      at += name_size;
      const auto size = read_raw<std::uint64_t>(b, at);
      at += 8;
      if (end - at < size) fail("malformed: section '" + name + "' runs past the payload");
      if (!sections_.emplace(name, b.substr(at, static_cast<std::size_t>(size))).second) {
        fail("malformed: section '" + name + "' appears twice");
      }
      at += static_cast<std::size_t>(size);
    }
    if (at != end) fail("malformed: " + std::to_string(end - at) + " bytes after the last section");
  }

  std::string bytes_;
  std::string source_;
  CheckpointHeader header_;
  std::map<std::string, std::string_view> sections_;
};

}  // namespace sphmix
