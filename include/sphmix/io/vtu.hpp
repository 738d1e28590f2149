#pragma once
/// \file
/// VTK output of particle sets: one XML UnstructuredGrid (.vtu) file per set and output time,
/// and PvdSeries, the .pvd collection that ties them into a time series for ParaView.
///
/// Each owned particle becomes a point with one VTK_VERTEX cell (so that every filter, and the
/// plain Surface representation, shows it). Every field of the set becomes a PointData array
/// named by its Tag::label:
///   - scalars (floating or integral, e.g. global_id): 1 component, in their own VTK type;
///   - fixed-size Eigen vectors of up to 3 entries: 3 components, padded with zeros;
///   - fixed-size Eigen matrices of up to 3 × 3: 9 components, row-major, padded into 3 × 3
///     (ParaView's tensor layout, so that a 2-D stress shows as a plane tensor with zz = 0);
///   - other fixed-size Eigen types: all entries, row-major.
/// Points are always 3-D: ParaView has no 2-D points, so z = 0 in 2-D.
/// Halo particles (indices ≥ owned_size()) are never written: they are copies of particles
/// written by their owner, and writing them would show duplicates.
///
/// The encoding is ASCII with numbers in their shortest exact form. Note that VTK's ASCII
/// reader does not parse "nan"/"inf", so a set holding non-finite values writes a file ParaView
/// refuses: check for blow-up before output if that matters.

#include <sphmix/io/atomic_file.hpp>
#include <sphmix/io/format.hpp>
#include <sphmix/particles/fields.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace sphmix {

/// Extra per-particle scalar arrays written beside the fields, for derived quantities (excess
/// pore pressure, mean effective stress ...): (name, values), one value per owned particle, or
/// one per particle including halo copies (the halo part is then ignored).
using PointScalars = std::vector<std::pair<std::string, std::vector<double>>>;

namespace detail {

/// Stands in for the writer's field visitor when checking a set's interface.
struct FieldVisitorProbe {
  template <class Tag, class Column>
  void operator()(Tag, const Column&) const {}
};

/// A fixed-size Eigen matrix or array (the value types of vector and tensor fields).
template <class V>
concept FixedEigen = std::is_base_of_v<Eigen::DenseBase<V>, V> && V::RowsAtCompileTime != Eigen::Dynamic &&
                     V::ColsAtCompileTime != Eigen::Dynamic;

/// VTK type name of an arithmetic value as written (long double is written as Float64).
template <class S>
constexpr const char* vtk_type_name() {
  if constexpr (std::is_enum_v<S>) {
    return vtk_type_name<std::underlying_type_t<S>>();
  } else if constexpr (std::is_same_v<S, bool>) {
    return "UInt8";
  } else if constexpr (std::is_floating_point_v<S>) {
    return std::is_same_v<S, float> ? "Float32" : "Float64";
  } else {
    static_assert(std::is_integral_v<S>, "vtu: field values must be arithmetic or fixed-size Eigen types");
    constexpr bool is_signed = std::is_signed_v<S>;
    if constexpr (sizeof(S) == 1) return is_signed ? "Int8" : "UInt8";
    if constexpr (sizeof(S) == 2) return is_signed ? "Int16" : "UInt16";
    if constexpr (sizeof(S) == 4) return is_signed ? "Int32" : "UInt32";
    static_assert(sizeof(S) <= 8, "vtu: integers wider than 64 bits have no VTK type");
    return is_signed ? "Int64" : "UInt64";
  }
}

/// How a field value type V is laid out in a VTK DataArray.
template <class V>
struct VtkLayout {
  static_assert(std::is_arithmetic_v<V> || std::is_enum_v<V>,
                "vtu: field values must be arithmetic or fixed-size Eigen types");
  using scalar = V;
  static constexpr int components = 1;
};

template <FixedEigen V>
struct VtkLayout<V> {
  using scalar = typename V::Scalar;
  static constexpr int rows = V::RowsAtCompileTime;
  static constexpr int cols = V::ColsAtCompileTime;
  static constexpr bool is_vector = rows == 1 || cols == 1;
  static constexpr bool small = rows <= 3 && cols <= 3;
  /// Padded: small vectors to 3 entries and small matrices to 3 × 3, since ParaView recognises
  /// vectors and tensors only by those component counts.
  static constexpr int components = !small ? rows * cols : (is_vector ? 3 : 9);
};

/// Writes a value's components, space separated.
template <class V, class Sink>
void write_components(Sink& sink, NumberFormatter& fmt, const V& v) {
  using L = VtkLayout<V>;
  if constexpr (L::components == 1 && !FixedEigen<V>) {
    if constexpr (std::is_same_v<V, long double>) {
      sink.write(fmt(static_cast<double>(v)));
    } else {
      sink.write(fmt(v));
    }
  } else {
    using S = typename L::scalar;
    // Written type: long double has no VTK counterpart and is narrowed like in vtk_type_name.
    using W = std::conditional_t<std::is_same_v<S, long double>, double, S>;
    const auto put = [&](int k, const S& x) {
      if (k != 0) sink.write(" ");
      sink.write(fmt(static_cast<W>(x)));
    };
    if constexpr (!L::small) {
      int k = 0;
      for (int r = 0; r < L::rows; ++r) {
        for (int c = 0; c < L::cols; ++c) put(k++, v.coeff(r, c));
      }
    } else if constexpr (L::is_vector) {
      const int n = L::rows * L::cols;
      for (int k = 0; k < 3; ++k) put(k, k < n ? v.coeff(L::cols == 1 ? k : 0, L::cols == 1 ? 0 : k) : S(0));
    } else {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) put(3 * r + c, r < L::rows && c < L::cols ? v.coeff(r, c) : S(0));
      }
    }
  }
}

template <class V>
constexpr const char* vtk_value_type_name() {
  using S = typename VtkLayout<V>::scalar;
  return vtk_type_name<S>();
}

/// One DataArray element with one tuple per line.
template <class Sink, class Column>
void write_data_array(Sink& sink, std::string_view indent, const std::string& name, const Column& column,
                      std::size_t n) {
  using V = typename Column::value_type;
  NumberFormatter fmt;
  sink.write(indent);
  sink.write("<DataArray type=\"");
  sink.write(vtk_value_type_name<V>());
  sink.write("\" Name=\"");
  sink.write(xml_escape(name));
  sink.write("\" NumberOfComponents=\"");
  sink.write(fmt(VtkLayout<V>::components));
  sink.write("\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) {
    write_components(sink, fmt, column[i]);
    sink.write("\n");
  }
  sink.write(indent);
  sink.write("</DataArray>\n");
}

/// Particles to write: the owned ones when the set distinguishes owned from halo.
template <class Set>
std::size_t owned_count(const Set& set) {
  if constexpr (requires {
                  { set.owned_size() } -> std::convertible_to<std::size_t>;
                }) {
    return static_cast<std::size_t>(set.owned_size());
  } else {
    return static_cast<std::size_t>(set.size());
  }
}

/// Array names must be unique: ParaView would silently show only one of two equal names.
template <class Set>
void check_names(const Set& set, const PointScalars& extra, std::size_t owned, std::size_t total) {
  std::vector<std::string> names;
  set.for_each_field([&names](auto tag, const auto&) { names.emplace_back(decltype(tag)::label); });
  for (const auto& [name, values] : extra) {
    if (values.size() != owned && values.size() != total) {
      throw std::invalid_argument("sphmix: vtu array '" + name + "' has " + std::to_string(values.size()) +
                                  " values for " + std::to_string(owned) + " owned particles");
    }
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  const auto dup = std::adjacent_find(names.begin(), names.end());
  if (dup != names.end()) throw std::invalid_argument("sphmix: vtu array name '" + *dup + "' is used twice");
  if (!names.empty() && names.front().empty()) throw std::invalid_argument("sphmix: vtu array with an empty name");
}

template <class Set, class Sink>
void write_vtu_to(Sink& sink, const Set& set, const PointScalars& extra) {
  const std::size_t n = owned_count(set);
  const std::size_t total = static_cast<std::size_t>(set.size());
  check_names(set, extra, n, total);
  const auto& position = set.template get<field::Position>();
  NumberFormatter fmt;

  sink.write("<?xml version=\"1.0\"?>\n");
  sink.write("<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  sink.write("  <UnstructuredGrid>\n");
  sink.write("    <Piece NumberOfPoints=\"");
  sink.write(fmt(n));
  sink.write("\" NumberOfCells=\"");
  sink.write(fmt(n));
  sink.write("\">\n");

  sink.write("      <PointData>\n");
  set.for_each_field(
      [&](auto tag, const auto& column) { write_data_array(sink, "        ", decltype(tag)::label, column, n); });
  for (const auto& [name, values] : extra) write_data_array(sink, "        ", name, values, n);
  sink.write("      </PointData>\n");

  sink.write("      <Points>\n");
  write_data_array(sink, "        ", "Points", position, n);
  sink.write("      </Points>\n");

  // One VTK_VERTEX (type 1) per particle: connectivity i, offset i + 1.
  sink.write("      <Cells>\n");
  sink.write("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) {
    sink.write(fmt(i));
    sink.write("\n");
  }
  sink.write("        </DataArray>\n");
  sink.write("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) {
    sink.write(fmt(i + 1));
    sink.write("\n");
  }
  sink.write("        </DataArray>\n");
  sink.write("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) sink.write("1\n");
  sink.write("        </DataArray>\n");
  sink.write("      </Cells>\n");

  sink.write("    </Piece>\n");
  sink.write("  </UnstructuredGrid>\n");
  sink.write("</VTKFile>\n");
}

}  // namespace detail

/// What write_vtu needs of a particle container: size(), get<field::Position>() (a vector of
/// fixed-size Eigen vectors) and for_each_field(f) calling f(tag, column) for every field.
/// owned_size() is used when present.
template <class Set>
concept VtuWritable =
    requires(const Set& set) {
      { set.size() } -> std::convertible_to<std::size_t>;
      { set.template get<field::Position>() };
      set.for_each_field(detail::FieldVisitorProbe{});
    } &&
    detail::FixedEigen<
        typename std::remove_cvref_t<decltype(std::declval<const Set&>().template get<field::Position>())>::value_type>;

/// The .vtu document for the owned particles of `set` plus the `extra` arrays.
/// Throws std::invalid_argument for an extra array of the wrong length or a repeated name.
template <VtuWritable Set>
[[nodiscard]] std::string format_vtu(const Set& set, const PointScalars& extra = {}) {
  std::string out;
  detail::StringSink sink{out};
  detail::write_vtu_to(sink, set, extra);
  return out;
}

/// Writes the owned particles of `set` plus the `extra` arrays to the .vtu file `path`,
/// atomically (see AtomicFile); parent directories are created.
template <VtuWritable Set>
void write_vtu(const std::filesystem::path& path, const Set& set, const PointScalars& extra = {}) {
  // Validate before touching the file system, so a bad call leaves not even a temporary file.
  detail::check_names(set, extra, detail::owned_count(set), static_cast<std::size_t>(set.size()));
  AtomicFile file(path);
  detail::write_vtu_to(file, set, extra);
  file.commit();
}

/// A ParaView .pvd collection: the time series of one or more datasets ("parts", e.g. "soil"
/// and "water"), rewritten atomically after each add() so that ParaView can open it at any
/// moment of a run and see every step written so far.
class PvdSeries {
 public:
  /// One output file of the series.
  struct Entry {
    double time;
    std::string part;  ///< dataset name; "" when the series has a single dataset
    std::string file;  ///< path relative to the .pvd's directory, '/' separated
  };

  /// A series written to `pvd_path` (nothing is written until the first add()).
  explicit PvdSeries(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) {}

  /// Records that `file` holds dataset `part` at `time` and rewrites the .pvd. A relative `file`
  /// is taken relative to the .pvd's directory; an absolute one is made relative to it where
  /// possible (so the output directory can be moved). An entry with the same time and part as
  /// an existing one replaces it (a step written again after a restart).
  void add(double time, const std::filesystem::path& file, std::string_view part = {}) {
    add_entry(time, file, part);
    write();
  }

  /// Like add() but without rewriting the file: for recording several parts of one step and
  /// then calling write() once.
  void add_entry(double time, const std::filesystem::path& file, std::string_view part = {}) {
    if (!std::isfinite(time)) throw std::invalid_argument("sphmix: PvdSeries time must be finite");
    if (file.empty()) throw std::invalid_argument("sphmix: PvdSeries file name is empty");
    const std::size_t p = part_index(part);
    Entry e{time, std::string(part), relative_name(file)};
    // Kept sorted by (time, part order): ParaView takes the order of the file for equal times.
    const auto less = [this](const Entry& a, const Entry& b) {
      if (a.time != b.time) return a.time < b.time;
      return part_index_of(a.part) < part_index_of(b.part);
    };
    const auto it = std::lower_bound(entries_.begin(), entries_.end(), e, less);
    if (it != entries_.end() && it->time == time && part_index_of(it->part) == p) {
      it->file = std::move(e.file);
    } else {
      entries_.insert(it, std::move(e));
    }
  }

  /// Rewrites the .pvd from the entries so far (atomically, see AtomicFile).
  void write() const { write_file_atomically(path_, str()); }

  /// The .pvd document.
  [[nodiscard]] std::string str() const {
    // part="k" is the dataset's index (the attribute VTK's collection reader groups by, which
    // older readers require to be an integer); name="..." labels the block in ParaView.
    std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    detail::NumberFormatter fmt;
    for (const Entry& e : entries_) {
      out += "    <DataSet timestep=\"";
      out += fmt(e.time);
      out += "\" group=\"\" part=\"";
      out += fmt(part_index_of(e.part));
      out += '"';
      if (!e.part.empty()) {
        out += " name=\"";
        out += detail::xml_escape(e.part);
        out += '"';
      }
      out += " file=\"";
      out += detail::xml_escape(e.file);
      out += "\"/>\n";
    }
    out += "  </Collection>\n</VTKFile>\n";
    return out;
  }

  /// Entries in file order: by time, then by the order in which parts first appeared.
  [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return entries_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::size_t part_index(std::string_view part) {
    const auto it = std::find(parts_.begin(), parts_.end(), part);
    if (it != parts_.end()) return static_cast<std::size_t>(it - parts_.begin());
    parts_.emplace_back(part);
    return parts_.size() - 1;
  }
  [[nodiscard]] std::size_t part_index_of(std::string_view part) const {
    return static_cast<std::size_t>(std::find(parts_.begin(), parts_.end(), part) - parts_.begin());
  }

  [[nodiscard]] std::string relative_name(const std::filesystem::path& file) const {
    if (file.is_relative()) return file.generic_string();
    const std::filesystem::path base = std::filesystem::absolute(path_).parent_path();
    const std::filesystem::path rel = file.lexically_normal().lexically_relative(base.lexically_normal());
    return rel.empty() ? file.generic_string() : rel.generic_string();
  }

  std::filesystem::path path_;
  std::vector<Entry> entries_;
  std::vector<std::string> parts_;
};

}  // namespace sphmix
