#pragma once
/// \file
/// What a run of a two-phase mixture needs in memory, before it is built, and what the process
/// may still take: so that a run too large for the machine is refused at once instead of
/// paging its way towards the memory limit.
///
/// The estimate is a sum over the containers a Mixture and its stepping policy keep, each
/// written as (element count) × sizeof(element type) of the real types: the particle columns
/// (ParticleSet::bytes_per_particle), the derived per-particle arrays and rates, the halo maps,
/// the cell lists, the four pair lists (PairList::Pair per pair), the implicit drag's per-pair
/// factors, the integrator's carried state and, if the caller keeps one, a copy of both
/// particle sets as the last good state. It counts the elements in use (size × sizeof), which
/// is what a run makes resident: the spare capacity of a std::vector is reserved address
/// space, but its pages are not touched, so it does not count against MemAvailable or a cgroup
/// limit (it does against RLIMIT_AS). docs/performance.md ("Memory") compares the estimate with
/// the measured peak resident set of the consolidation example.

#include <sphmix/neighbour/pair_list.hpp>
#include <sphmix/physics/fields.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace sphmix {

/// The sizes a run's memory depends on. Counts are doubles so that an absurd spacing gives a
/// huge estimate, not an overflowed one.
struct RunSize {
  double soil = 0;        ///< owned soil particles
  double water = 0;       ///< owned water particles
  double soil_halo = 0;   ///< soil ghost (halo) particles
  double water_halo = 0;  ///< water ghost (halo) particles
  /// Neighbours per target in each of the four pair lists (within the search radius, the
  /// target itself included where it is in the source set); lattice_neighbours for a lattice.
  double neighbours = 0;
  /// Ratio of the cell edge (the search radius) to the spacing: sets the number of cells.
  double search_radius_over_spacing = 1;
  int threads = 1;             ///< histograms of the parallel cell-list build, one per thread
  bool velocity_verlet = true;  ///< the state the carried rates were evaluated at is kept
  bool last_good_copy = false;  ///< the caller keeps a copy of both particle sets
};

/// Bytes a run holds, by part, and per owned particle of each phase.
struct MemoryEstimate {
  double particles = 0;       ///< particle columns, owned + halo
  double pair_lists = 0;      ///< the four pair lists and their row offsets
  double pair_factors = 0;    ///< per-pair coefficients of the implicit drag
  double cell_lists = 0;      ///< the two cell lists
  double derived = 0;         ///< volumes, corrections, gradients, rates, halo maps, search records
  double integrator = 0;      ///< state at the start of the step and carried rates
  double scratch = 0;         ///< workspace shared by the terms and the walls (the larger phase)
  double last_good = 0;       ///< copy of both particle sets (when kept)
  double transient = 0;       ///< extra held while a checkpoint is written or a pair list grows
  double soil_per_particle = 0;   ///< bytes of arrays indexed by soil particles, per owned soil particle
  double water_per_particle = 0;  ///< the same for water
  /// Everything held between steps.
  [[nodiscard]] double steady() const {
    return particles + pair_lists + pair_factors + cell_lists + derived + integrator + scratch + last_good;
  }
  /// The peak: steady() plus the largest transient.
  [[nodiscard]] double peak() const { return steady() + transient; }
};

/// Lattice points (unit spacing, Dim axes) strictly within `radius` of a lattice point, the
/// point itself included: the neighbours a particle of a regular lattice has in a search of
/// that radius (in spacings), in the interior. Mirror ghosts fill the supports at the walls.
template <int Dim>
  requires SupportedDimension<Dim>
double lattice_neighbours(double radius) {
  const long k = static_cast<long>(std::floor(radius));
  const double r2 = radius * radius;
  double count = 0;
  for (long i = -k; i <= k; ++i) {
    for (long j = -k; j <= k; ++j) {
      if constexpr (Dim == 2) {
        count += double(i * i + j * j) < r2 ? 1 : 0;
      } else {
        for (long l = -k; l <= k; ++l) count += double(i * i + j * j + l * l) < r2 ? 1 : 0;
      }
    }
  }
  return count;
}

/// Halo particles of a cell-centred lattice box of `cells` particles per axis with a mirror wall
/// on every face: the particles within `reach` (in spacings; the kernel support) of a face are
/// imaged through it, and those near two or three faces through each subset of them too, so
/// the box with its ghosts is the lattice grown by `layers` on every side.
template <int Dim>
  requires SupportedDimension<Dim>
double mirrored_box_halo(const std::array<double, Dim>& cells, double reach) {
  // Rows at (j + ½) spacings from a face, j = 0, 1, ...: those with j + ½ < reach are imaged.
  const double layers = std::max(0.0, std::ceil(reach - 0.5));
  double inner = 1;
  double outer = 1;
  for (int d = 0; d < Dim; ++d) {
    inner *= cells[d];
    outer *= cells[d] + 2 * std::min(layers, cells[d]);
  }
  return outer - inner;
}

/// The memory a run of mixture type M (a Mixture with its standard stepping policy:
/// PaperMixtureStep, ghost walls) needs at size `r`. See the file comment for what is counted.
template <class M>
MemoryEstimate estimate_memory(const RunSize& r) {
  using T = typename M::scalar_type;
  using vec = typename M::vec;
  using mat = typename M::mat;
  using Pair = typename PairList<M::dim, T>::Pair;
  constexpr double st = sizeof(T), sv = sizeof(vec), sm = sizeof(mat), s3 = sizeof(Mat3<T>), si = sizeof(index_t);
  constexpr double sd = sizeof(double);  // the drag's workspace is double whatever T is
  const double ns = r.soil, nw = r.water;
  const double Ns = r.soil + r.soil_halo, Nw = r.water + r.water_halo;  // owned + halo
  const double k = r.neighbours;
  MemoryEstimate e;

  e.particles = Ns * double(decltype(M::soil)::bytes_per_particle) + Nw * double(decltype(M::water)::bytes_per_particle);
  // soil_soil and soil_water have soil targets, water_water and water_soil water targets.
  const double soil_lists = 2 * (ns * k * double(sizeof(Pair)) + (ns + 1) * si);
  const double water_lists = 2 * (nw * k * double(sizeof(Pair)) + (nw + 1) * si);
  e.pair_lists = soil_lists + water_lists;
  // DarcyDrag: c and g (double) and the neighbour index (4 bytes) per cross pair; S, C and C/m
  // per particle. PorePressureCoupling: p̄ per soil particle, owned + halo.
  const double per_cross_pair = 2 * sd + sizeof(std::uint32_t);
  const double soil_factors = ns * k * per_cross_pair + 3 * ns * sd + Ns * sd;
  const double water_factors = nw * k * per_cross_pair + 3 * nw * sd;
  e.pair_factors = soil_factors + water_factors;
  // CellList per built point: the slot's particle, the point's cell and Dim sorted
  // coordinates; per cell its start and one histogram entry per build chunk.
  const double cells_per_point = 1.0 / std::pow(r.search_radius_over_spacing, M::dim);
  auto cell_list = [&](double n) {
    return n * (si + sizeof(std::size_t) + M::dim * st) + n * cells_per_point * si * (1 + std::max(r.threads, 1));
  };
  e.cell_lists = cell_list(Ns) + cell_list(Nw);
  // Derived fields: volume and kernel correction (owned + halo), the soil's cross-phase
  // correction (owned + halo), velocity gradients and divergences (owned), the rates (owned),
  // the halo maps (source, rotation, plane bits) and the search records (positions of the
  // sources and the other phase's owned targets, the halo's sources and planes).
  const double halo_entry = si + sm + sizeof(unsigned);
  const double soil_derived = Ns * (st + 2 * sm) + ns * (s3 + st) + ns * (sv + 2 * st + s3) + r.soil_halo * halo_entry +
                              Ns * sv + nw * sv + r.soil_halo * (si + sizeof(unsigned));
  const double water_derived = Nw * (st + sm) + nw * (sm + st) + nw * (sv + st) + r.water_halo * halo_entry + Nw * sv +
                               ns * sv + r.water_halo * (si + sizeof(unsigned));
  e.derived = soil_derived + water_derived;
  // The integrator's state at the start of the step (x, v, ρ, n, σ′ and the rates at it, the
  // half-step velocities), and under velocity Verlet the state the carried rates were
  // evaluated at.
  const double soil_integrator = ns * (4 * sv + 4 * st + 2 * s3) + (r.velocity_verlet ? ns * (sv + 2 * st + s3) : 0);
  const double water_integrator = nw * (4 * sv + 2 * st) + (r.velocity_verlet ? nw * (sv + st) : 0);
  e.integrator = soil_integrator + water_integrator;
  // Mixture::Scratch (two scalar, two vector, one matrix and one flag array) and the walls'
  // per-particle scratch (near walls, first image), sized by the larger phase.
  const double nmax = std::max(Ns, Nw);
  e.scratch = nmax * (2 * st + 2 * sv + sm + 1) + std::max(ns, nw) * (sizeof(unsigned) + si);
  if (r.last_good_copy) e.last_good = e.particles;
  // A checkpoint (CheckpointWriter) appends its payload (the owned particles and the carried
  // rates' state) to a string, which holds its old and its new buffer at its last growth, and
  // then copies it with the header into the file's bytes: up to three payloads at once. A pair
  // list that grows is held twice while it is copied. The larger of the two.
  const double payload = ns * double(decltype(M::soil)::bytes_per_particle) +
                         nw * double(decltype(M::water)::bytes_per_particle) +
                         (r.velocity_verlet ? ns * (sv + 2 * st + s3) + nw * (sv + st) : 0);
  e.transient = std::max(3 * payload, std::max(ns, nw) * k * double(sizeof(Pair)));

  const double soil_sets = Ns * double(decltype(M::soil)::bytes_per_particle) * (r.last_good_copy ? 2 : 1);
  const double water_sets = Nw * double(decltype(M::water)::bytes_per_particle) * (r.last_good_copy ? 2 : 1);
  if (ns > 0)
    e.soil_per_particle =
        (soil_sets + soil_lists + soil_factors + cell_list(Ns) + soil_derived + soil_integrator) / ns;
  if (nw > 0)
    e.water_per_particle =
        (water_sets + water_lists + water_factors + cell_list(Nw) + water_derived + water_integrator) / nw;
  return e;
}

/// The sizes of a built mixture: its particle and halo counts and the mean neighbours per
/// target of its pair lists (after an evaluation; 0 before).
template <class M>
RunSize run_size_of(const M& m) {
  RunSize r;
  r.soil = double(m.soil.owned_size());
  r.water = double(m.water.owned_size());
  r.soil_halo = double(m.soil.halo_size());
  r.water_halo = double(m.water.halo_size());
  const double targets = 2 * (r.soil + r.water);
  const double pairs =
      double(m.soil_soil.size() + m.soil_water.size() + m.water_water.size() + m.water_soil.size());
  r.neighbours = targets > 0 ? pairs / targets : 0;
  r.search_radius_over_spacing = double(m.kernel.support_radius() + m.skin) / double(m.params.spacing);
  return r;
}

/// What the process may still take, and which limit sets it.
struct MemoryAvailable {
  double bytes = std::numeric_limits<double>::infinity();
  std::string source = "no limit found";  ///< "MemAvailable (/proc/meminfo)", "cgroup ...", "RLIMIT_AS"
};

namespace detail::resources {
// The value of a "Key:   123 kB" line of a /proc file, in bytes; negative if absent.
inline double proc_kb(const char* path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.compare(0, key.size() + 1, key + ":") != 0) continue;
    std::istringstream fields(line.substr(key.size() + 1));
    double kb = -1;
    fields >> kb;
    return kb >= 0 ? kb * 1024.0 : -1.0;
  }
  return -1.0;
}
// The number in a one-line cgroup file; negative if absent or "max".
inline double cgroup_value(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return -1.0;
  try {
    return std::stod(word);
  } catch (const std::exception&) {
    return -1.0;
  }
}
// This process's cgroup (v2) directory: /sys/fs/cgroup plus the path of the "0::" line of
// /proc/self/cgroup; /sys/fs/cgroup itself when that directory has no memory.max (inside a
// container the namespace's root is the process's cgroup).
inline std::string cgroup_dir() {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    if (line.compare(0, 3, "0::") != 0) continue;
    const std::string dir = "/sys/fs/cgroup" + (line.size() > 3 && line[3] == '/' ? line.substr(3) : "/");
    if (std::ifstream(dir + "/memory.max").good()) return dir;
  }
  return "/sys/fs/cgroup";
}
}  // namespace detail::resources

/// The memory this process may still take: the least of MemAvailable (/proc/meminfo), the
/// cgroup's memory.max less its memory.current (cgroup v2, when limited) and, when RLIMIT_AS is
/// set, that limit less the address space already mapped (VmSize). Infinite when none is found.
inline MemoryAvailable available_memory() {
  MemoryAvailable a;
  auto take = [&a](double bytes, std::string source) {
    if (bytes >= 0 && bytes < a.bytes) {
      a.bytes = bytes;
      a.source = std::move(source);
    }
  };
  take(detail::resources::proc_kb("/proc/meminfo", "MemAvailable"), "MemAvailable (/proc/meminfo)");
  const std::string dir = detail::resources::cgroup_dir();
  const double limit = detail::resources::cgroup_value(dir + "/memory.max");
  const double current = detail::resources::cgroup_value(dir + "/memory.current");
  if (limit >= 0) take(std::max(0.0, limit - std::max(current, 0.0)), "cgroup limit (" + dir + "/memory.max less memory.current)");
  rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
    const double mapped = std::max(0.0, detail::resources::proc_kb("/proc/self/status", "VmSize"));
    take(std::max(0.0, double(rl.rlim_cur) - mapped), "RLIMIT_AS less the mapped address space");
  }
  return a;
}

/// The process's resident set now (VmRSS) and its peak so far (VmHWM), in bytes; negative
/// where /proc/self/status does not tell.
inline double resident_bytes() { return detail::resources::proc_kb("/proc/self/status", "VmRSS"); }
inline double peak_resident_bytes() { return detail::resources::proc_kb("/proc/self/status", "VmHWM"); }

/// Bytes for a message: "812 MiB", "3.05 GiB", "2.71e+03 TiB"; "unlimited" when infinite (no
/// limit found by available_memory).
inline std::string format_bytes(double bytes) {
  if (!std::isfinite(bytes)) return "unlimited";
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (u < 4 && std::abs(bytes) >= 1024.0) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g %s", bytes, units[u]);
  return buf;
}

}  // namespace sphmix
