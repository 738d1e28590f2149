#pragma once
/// \file
/// Checkpoints of a mixture run: the complete state in one checkpoint file
/// (io/checkpoint_file.hpp, its format and its reader and writer), from which a fresh process
/// continues bit for bit.
///
/// save_mixture/load_mixture store the owned particles of both phases (every ParticleSet
/// column), the time and the neighbour-search records; save_integrator/load_integrator the
/// rates velocity Verlet carries from one step into the next. Restoring rebuilds the cached pair lists
/// from the positions they were last searched at, exactly as the running simulation built them,
/// so a restarted run refreshes the same lists in the same order and its round-off is the same
/// as the uninterrupted run's (a fresh search at the restored positions would order and select
/// pairs differently). This mirrors SteppingPolicyWith::evaluate's search protocol; the
/// bit-for-bit restart test (tests/reliability) guards the two against drifting apart.

#include <sphmix/boundary/plate.hpp>
#include <sphmix/io/checkpoint_file.hpp>
#include <sphmix/physics/mixture.hpp>
#include <sphmix/verification/load_history.hpp>

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace sphmix {

// ---- particle sets, mixtures, plates, load histories --------------------------------------

/// Every column of the owned particles of `set`, as sections "<phase>.<field label>".
template <class Set>
void save_particles(CheckpointWriter& w, std::string_view phase, const Set& set) {
  const std::size_t n = set.owned_size();
  set.for_each_field(
      [&](auto tag, const auto& column) { w.put_array(std::string(phase) + "." + decltype(tag)::label, column, n); });
}

/// Replaces the particles of `set` (halo dropped) by `count` owned particles read from the
/// sections save_particles wrote. Every field of the set must be present with `count` values.
template <class Set>
void load_particles(const CheckpointReader& r, std::string_view phase, Set& set, std::size_t count) {
  std::vector<std::string> labels;
  set.for_each_field([&](auto tag, const auto&) { labels.emplace_back(decltype(tag)::label); });
  // Verify every section before touching the set, so a bad file leaves it as it was.
  std::size_t k = 0;
  std::vector<std::string_view> data(labels.size());
  set.for_each_field([&](auto, const auto& column) {
    using V = typename std::remove_cvref_t<decltype(column)>::value_type;
    const std::string name = std::string(phase) + "." + labels[k];
    const std::string_view b = r.bytes(name);
    if (b.size() != count * detail::checkpoint::element_bytes<V>()) {
      r.fail("section '" + name + "' has " + std::to_string(b.size()) + " bytes, expected " + std::to_string(count) +
             " particles x " + std::to_string(detail::checkpoint::element_bytes<V>()));
    }
    data[k++] = b;
  });
  set.clear_halo();
  set.permute({});
  set.reserve(count);
  for (std::size_t i = 0; i < count; ++i) set.add(global_id_t(0), Set::vector_type::Zero());
  k = 0;
  set.for_each_column([&](auto& column) {
    using V = typename std::remove_reference_t<decltype(column)>::value_type;
    constexpr std::size_t size = detail::checkpoint::element_bytes<V>();
    for (std::size_t i = 0; i < count; ++i) detail::checkpoint::read_element(data[k].data() + i * size, column[i]);
    ++k;
  });
}

namespace detail::checkpoint {

template <class M>
void save_search(CheckpointWriter& w, std::string_view name, const typename M::SearchRecord& rec) {
  const std::string p = std::string(name) + ".";
  w.put<std::uint8_t>(p + "valid", rec.valid ? 1 : 0);
  w.put_array(p + "source_x", rec.source_x);
  w.put_array(p + "target_x", rec.target_x);
  w.put_array(p + "halo_source", rec.halo_source);
  w.put_array(p + "halo_planes", rec.halo_planes);
  w.put<std::uint64_t>(p + "searches", rec.searches);
  w.put<std::uint64_t>(p + "refreshes", rec.refreshes);
}

template <class M>
typename M::SearchRecord load_search(const CheckpointReader& r, std::string_view name) {
  const std::string p = std::string(name) + ".";
  typename M::SearchRecord rec;
  rec.valid = r.get<std::uint8_t>(p + "valid") != 0;
  rec.source_x = r.get_array<typename M::vec>(p + "source_x");
  rec.target_x = r.get_array<typename M::vec>(p + "target_x");
  rec.halo_source = r.get_array<index_t>(p + "halo_source");
  rec.halo_planes = r.get_array<unsigned>(p + "halo_planes");
  rec.searches = static_cast<index_t>(r.get<std::uint64_t>(p + "searches"));
  rec.refreshes = static_cast<index_t>(r.get<std::uint64_t>(p + "refreshes"));
  if (rec.halo_source.size() != rec.halo_planes.size() || rec.halo_source.size() > rec.source_x.size()) {
    r.fail("section '" + p + "halo_source' does not match '" + p + "halo_planes' and '" + p + "source_x'");
  }
  return rec;
}

}  // namespace detail::checkpoint

/// Header fields for a checkpoint of mixture `m` under scenario fingerprint `hash`.
template <class M>
CheckpointHeader mixture_checkpoint_header(const M& m, std::uint64_t hash) {
  CheckpointHeader h;
  h.dimension = static_cast<std::uint32_t>(M::dim);
  h.scalar_size = static_cast<std::uint32_t>(sizeof(typename M::scalar_type));
  h.scenario_hash = hash;
  h.soil_count = m.soil.owned_size();
  h.water_count = m.water.owned_size();
  return h;
}

/// What a reader of mixture `M` checkpoints must find in the header.
template <class M>
CheckpointReader::Expect mixture_checkpoint_expect(std::uint64_t hash) {
  return {static_cast<std::uint32_t>(M::dim), static_cast<std::uint32_t>(sizeof(typename M::scalar_type)), hash, true};
}

/// Both phases (owned particles, every field), the time, the held flag, the drift weight and
/// the neighbour-search records of mixture `m`.
template <class M>
void save_mixture(CheckpointWriter& w, const M& m) {
  save_particles(w, "soil", m.soil);
  save_particles(w, "water", m.water);
  w.put("mixture.time", m.time);
  w.put<std::uint8_t>("mixture.soil_held", m.soil_held ? 1 : 0);
  w.put("mixture.drift_weight", m.drift_weight);
  detail::checkpoint::save_search<M>(w, "mixture.soil_search", m.soil_search);
  detail::checkpoint::save_search<M>(w, "mixture.water_search", m.water_search);
}

/// Restores what save_mixture wrote into `m`, a mixture made with the same kernel, materials
/// and parameters (for example by the same set-up function), and rebuilds its pair lists as
/// they were when the checkpoint was written (see the file comment).
template <class M>
void load_mixture(const CheckpointReader& r, M& m) {
  const auto soil_search = detail::checkpoint::load_search<M>(r, "mixture.soil_search");
  const auto water_search = detail::checkpoint::load_search<M>(r, "mixture.water_search");
  const auto time = r.get<typename M::scalar_type>("mixture.time");
  const bool held = r.get<std::uint8_t>("mixture.soil_held") != 0;
  const auto drift = r.get<typename M::scalar_type>("mixture.drift_weight");
  load_particles(r, "soil", m.soil, static_cast<std::size_t>(r.header().soil_count));
  load_particles(r, "water", m.water, static_cast<std::size_t>(r.header().water_count));
  m.time = time;
  m.soil_held = held;
  m.drift_weight = drift;
  m.soil_search = soil_search;
  m.water_search = water_search;
  m.soil_halo.clear();
  m.water_halo.clear();
  // The lists as SteppingPolicyWith::evaluate last built them: soil cells over the soil
  // (owned + halo) at the last soil search, soil targets first, then the owned water; water
  // cells over the water at the last water search, water targets first, then the owned soil.
  // At the next evaluation they are refreshed (or searched again) like the running run's.
  if (soil_search.valid) {
    const auto& xs = soil_search.source_x;
    m.soil_cells.build(xs);
    m.soil_soil.build(m.kernel, m.soil_cells, xs, xs.size() - soil_search.halo_source.size());
    m.water_soil.build(m.kernel, m.soil_cells, soil_search.target_x, soil_search.target_x.size());
  }
  if (water_search.valid) {
    const auto& xw = water_search.source_x;
    m.water_cells.build(xw);
    m.water_water.build(m.kernel, m.water_cells, xw, xw.size() - water_search.halo_source.size());
    m.soil_water.build(m.kernel, m.water_cells, water_search.target_x, water_search.target_x.size());
  }
}

/// The integrator's carried-over rates, as sections "integrator.*": whether the next step
/// starts from cached rates (velocity Verlet) and, if so, the state they were evaluated at
/// (Mixture::rates_state). Call with the policy that ran the steps.
template <class Step, class M>
void save_integrator(CheckpointWriter& w, const Step& step, const M& m) {
  w.put<std::uint8_t>("integrator.rates_cached", step.rates_cached() ? 1 : 0);
  if (!step.rates_cached()) return;
  const auto& r = m.rates_state;
  w.put_array("integrator.soil_velocity", r.soil_velocity);
  w.put_array("integrator.soil_density", r.soil_density);
  w.put_array("integrator.soil_porosity", r.soil_porosity);
  w.put_array("integrator.soil_stress", r.soil_stress);
  w.put_array("integrator.water_velocity", r.water_velocity);
  w.put_array("integrator.water_density", r.water_density);
}

/// Reads what save_integrator wrote, checking every section against the header's particle
/// counts, without touching any state: the recorded rate state, or nothing if the writer's
/// next step was to evaluate afresh.
template <class M>
std::optional<typename M::RatesState> read_integrator(const CheckpointReader& r) {
  if (r.get<std::uint8_t>("integrator.rates_cached") == 0) return std::nullopt;
  using T = typename M::scalar_type;
  const auto ns = static_cast<std::size_t>(r.header().soil_count);
  const auto nw = static_cast<std::size_t>(r.header().water_count);
  typename M::RatesState state;
  state.soil_velocity = r.get_array<typename M::vec>("integrator.soil_velocity", ns);
  state.soil_density = r.get_array<T>("integrator.soil_density", ns);
  state.soil_porosity = r.get_array<T>("integrator.soil_porosity", ns);
  state.soil_stress = r.get_array<Mat3<T>>("integrator.soil_stress", ns);
  state.water_velocity = r.get_array<typename M::vec>("integrator.water_velocity", nw);
  state.water_density = r.get_array<T>("integrator.water_density", nw);
  return state;
}

/// Puts the integrator back as read_integrator found it. Call after load_mixture and after
/// the boundary handlers' state is restored: cached rates are evaluated again from the
/// recorded state (SteppingPolicyWith::restore_cached_rates) with the handlers as they were
/// when the rates were first evaluated.
template <class Step, class M>
void restore_integrator(Step& step, M& m, std::optional<typename M::RatesState> state) {
  step.invalidate();
  if (!state) return;
  m.rates_state = std::move(*state);
  step.restore_cached_rates(m);
}

/// read_integrator and restore_integrator in one call.
template <class Step, class M>
void load_integrator(const CheckpointReader& r, Step& step, M& m) {
  restore_integrator(step, m, read_integrator<M>(r));
}

/// A plate's running state (Plate::State: position, motion, measurements, history and last
/// step's contact rows, which the next step's predictor uses) as sections "<name>.*".
template <int Dim, class T>
void save_plate(CheckpointWriter& w, std::string_view name, const typename Plate<Dim, T>::State& s) {
  const std::string p = std::string(name) + ".";
  w.put(p + "point", s.point);
  w.put(p + "origin", s.origin);
  w.put(p + "reaction", s.reaction);
  w.put(p + "velocity", s.velocity);
  w.put(p + "ghost_force", s.ghost_force);
  w.put(p + "stress", s.stress);
  w.put(p + "removed_mass", s.removed_mass);
  w.put(p + "max_penetration", s.max_penetration);
  w.put(p + "servo_integral", s.servo_integral);
  w.put(p + "pinned_stress", s.pinned_stress);
  std::vector<T> history;
  history.reserve(5 * s.history.size());
  for (const auto& h : s.history)
    history.insert(history.end(), {h.time, h.stress, h.target, h.displacement, h.velocity});
  w.put_array(p + "history", history);
  auto contact = [&](const std::string& what, const auto& rows) {
    std::vector<std::uint64_t> index;
    std::vector<Vec<Dim, T>> value;
    for (const auto& [i, v] : rows) {
      index.push_back(static_cast<std::uint64_t>(i));
      value.push_back(v);
    }
    w.put_array(p + what + ".index", index);
    w.put_array(p + what + ".value", value);
  };
  contact("soil_contact", s.soil_contact);
  contact("water_contact", s.water_contact);
  w.put(p + "contact_sizes.soil", static_cast<std::uint64_t>(s.contact_sizes.first));
  w.put(p + "contact_sizes.water", static_cast<std::uint64_t>(s.contact_sizes.second));
}

template <int Dim, class T>
typename Plate<Dim, T>::State load_plate(const CheckpointReader& r, std::string_view name) {
  const std::string p = std::string(name) + ".";
  typename Plate<Dim, T>::State s;
  s.point = r.get<Vec<Dim, T>>(p + "point");
  s.origin = r.get<Vec<Dim, T>>(p + "origin");
  s.reaction = r.get<Vec<Dim, T>>(p + "reaction");
  s.velocity = r.get<Vec<Dim, T>>(p + "velocity");
  s.ghost_force = r.get<Vec<Dim, T>>(p + "ghost_force");
  s.stress = r.get<T>(p + "stress");
  s.removed_mass = r.get<T>(p + "removed_mass");
  s.max_penetration = r.get<T>(p + "max_penetration");
  s.servo_integral = r.get<T>(p + "servo_integral");
  s.pinned_stress = r.get<T>(p + "pinned_stress");
  const std::vector<T> h = r.get_array<T>(p + "history");
  if (h.size() % 5 != 0) r.fail("section '" + p + "history' does not hold whole records of 5 values");
  s.history.reserve(h.size() / 5);
  for (std::size_t k = 0; k < h.size(); k += 5) s.history.push_back({h[k], h[k + 1], h[k + 2], h[k + 3], h[k + 4]});
  auto contact = [&](const std::string& what, auto& rows) {
    const auto index = r.get_array<std::uint64_t>(p + what + ".index");
    const auto value = r.get_array<Vec<Dim, T>>(p + what + ".value", index.size());
    rows.clear();
    for (std::size_t k = 0; k < index.size(); ++k) rows.emplace_back(static_cast<index_t>(index[k]), value[k]);
  };
  contact("soil_contact", s.soil_contact);
  contact("water_contact", s.water_contact);
  s.contact_sizes = {static_cast<index_t>(r.get<std::uint64_t>(p + "contact_sizes.soil")),
                     static_cast<index_t>(r.get<std::uint64_t>(p + "contact_sizes.water"))};
  return s;
}

/// A Duhamel load history (time, stress pairs).
inline void save_load_history(CheckpointWriter& w, std::string_view name, const verification::LoadHistory& load) {
  std::vector<double> v;
  v.reserve(2 * load.size());
  for (const auto& s : load.samples()) v.insert(v.end(), {s.time, s.stress});
  w.put_array(name, v);
}

inline verification::LoadHistory load_load_history(const CheckpointReader& r, std::string_view name) {
  const std::vector<double> v = r.get_array<double>(name);
  if (v.size() % 2 != 0) r.fail("section '" + std::string(name) + "' does not hold (time, stress) pairs");
  verification::LoadHistory load;
  load.reserve(v.size() / 2);
  try {
    for (std::size_t k = 0; k < v.size(); k += 2) load.add(v[k], v[k + 1]);
  } catch (const std::invalid_argument& e) {
    r.fail("section '" + std::string(name) + "': " + e.what());
  }
  return load;
}

}  // namespace sphmix
