#pragma once
/// \file
/// ParticleSet: structure-of-arrays storage of one phase's particles, with typed field tags.
///
/// Layout: one contiguous std::vector per field. The first `owned_size()` particles belong to
/// this set; after them come halo copies of particles owned elsewhere (another rank, or a
/// periodic image). Neighbour searches see owned and halo particles alike; updates loop over
/// owned particles only. Every set carries `field::GlobalId`, stable across reorders and
/// removals, so that a particle can be followed and (later) exchanged between ranks.

#include <sphmix/particles/fields.hpp>

#include <algorithm>
#include <cassert>
#include <functional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

namespace sphmix {

namespace detail {
template <class Tag, class... Tags>
inline constexpr bool contains_v = (std::is_same_v<Tag, Tags> || ...);

template <class... Tags>
inline constexpr bool unique_v = true;
template <class Head, class... Tail>
inline constexpr bool unique_v<Head, Tail...> = (!contains_v<Head, Tail...>)&&unique_v<Tail...>;
}  // namespace detail

template <int Dim, Scalar T, FieldTag... Tags>
  requires SupportedDimension<Dim> && detail::contains_v<field::Position, Tags...> &&
           (!detail::contains_v<field::GlobalId, Tags...>) && detail::unique_v<Tags...>
class ParticleSet {
 public:
  static constexpr int dim = Dim;
  using scalar_type = T;
  using vector_type = Vec<Dim, T>;

  /// True when the set stores field Tag.
  template <class Tag>
  static constexpr bool has = std::is_same_v<Tag, field::GlobalId> || detail::contains_v<Tag, Tags...>;

  /// Number of particles, owned and halo.
  [[nodiscard]] index_t size() const { return std::get<0>(data_).size(); }
  /// Particles this set owns: indices [0, owned_size()).
  [[nodiscard]] index_t owned_size() const { return owned_; }
  /// Halo copies: indices [owned_size(), size()).
  [[nodiscard]] index_t halo_size() const { return size() - owned_; }

  /// The whole column of field Tag.
  template <class Tag>
    requires has<Tag>
  [[nodiscard]] std::vector<field_value_t<Tag, Dim, T>>& get() {
    return column<Tag>();
  }
  template <class Tag>
    requires has<Tag>
  [[nodiscard]] const std::vector<field_value_t<Tag, Dim, T>>& get() const {
    return const_cast<ParticleSet*>(this)->template get<Tag>();
  }

  /// One value of field Tag.
  template <class Tag>
    requires has<Tag>
  [[nodiscard]] field_value_t<Tag, Dim, T>& get(index_t i) {
    assert(i < size());
    return get<Tag>()[i];
  }
  template <class Tag>
    requires has<Tag>
  [[nodiscard]] const field_value_t<Tag, Dim, T>& get(index_t i) const {
    assert(i < size());
    return get<Tag>()[i];
  }

  /// Appends an owned particle with every field zero and the given global id, at `position`.
  /// Returns its index. Not allowed while halo copies are present.
  index_t add(global_id_t id, const vector_type& position) {
    if (halo_size() != 0) {
      throw std::logic_error("ParticleSet::add: clear the halo before adding owned particles");
    }
    const index_t i = append(id, position);
    ++owned_;
    return i;
  }

  /// Appends a halo copy of a particle owned elsewhere; fields other than id and position are
  /// zero until the caller fills them.
  index_t add_halo(global_id_t id, const vector_type& position) { return append(id, position); }

  /// Appends a halo copy of particle `src` with every field equal, then moved to `position`.
  index_t add_halo_copy(index_t src, const vector_type& position) {
    const index_t g = grow_halo(1);
    copy_to_halo(g, src, position);
    return g;
  }

  /// Appends `count` halo slots, to be filled with copy_to_halo, and returns the index of the
  /// first. For handlers that count their halo copies first and then write them in parallel,
  /// each at a known index (MirrorWalls): the columns grow once, not once per copy and column.
  index_t grow_halo(index_t count) {
    const index_t first = size();
    for_each_column([n = first + count](auto& c) { c.resize(n); });
    return first;
  }

  /// Makes halo slot g (from grow_halo) a copy of particle `src`, with every field equal, then
  /// moved to `position`. Copies into distinct slots may run concurrently.
  void copy_to_halo(index_t g, index_t src, const vector_type& position) {
    assert(g >= owned_ && g < size() && src < size());
    for_each_column([g, src](auto& c) { c[g] = c[src]; });
    get<field::Position>(g) = position;
  }

  /// Drops every halo copy.
  void clear_halo() {
    for_each_column([this](auto& c) { c.resize(owned_); });
  }

  /// Removes the owned particles for which pred(i) is true, keeping the order of the rest.
  /// Returns how many were removed. Halo copies must be cleared first.
  template <class Pred>
  index_t remove_if(Pred&& pred) {
    if (halo_size() != 0) {
      throw std::logic_error("ParticleSet::remove_if: clear the halo before removing particles");
    }
    std::vector<index_t> keep;
    keep.reserve(size());
    for (index_t i = 0; i < size(); ++i) {
      if (!pred(i)) keep.push_back(i);
    }
    const index_t removed = size() - keep.size();
    if (removed != 0) permute(keep);
    return removed;
  }

  /// Reorders (or selects) owned particles: afterwards, particle k is the old particle
  /// order[k]. `order` must list distinct indices; missing ones are dropped.
  void permute(const std::vector<index_t>& order) {
    if (halo_size() != 0) {
      throw std::logic_error("ParticleSet::permute: clear the halo before reordering");
    }
    // A selection in increasing order (what remove_if makes, every step that water leaves
    // through a drained plate) is compacted in place: each slot is written from one at or
    // after it, and the columns keep their capacity, so the halo added next does not grow
    // (reallocate and copy) every column again.
    const bool increasing = std::adjacent_find(order.begin(), order.end(), std::greater_equal<index_t>()) == order.end() &&
                            (order.empty() || order.back() < size());
    for_each_column([&order, increasing](auto& c) {
      if (increasing) {
        for (index_t k = 0; k < order.size(); ++k) {
          if (order[k] != k) c[k] = c[order[k]];
        }
        c.resize(order.size());
        return;
      }
      std::remove_reference_t<decltype(c)> out;
      out.reserve(order.size());
      for (index_t k : order) out.push_back(c[k]);
      c.swap(out);
    });
    owned_ = order.size();
  }

  /// Reserves capacity in every column.
  void reserve(index_t n) {
    for_each_column([n](auto& c) { c.reserve(n); });
  }

  /// Bytes one particle takes in the columns: the sum of the sizes of its field values.
  static constexpr std::size_t bytes_per_particle =
      sizeof(field_value_t<field::GlobalId, Dim, T>) + (sizeof(field_value_t<Tags, Dim, T>) + ...);

  /// Bytes the columns hold allocated (their capacities), halo slots and spare capacity included.
  [[nodiscard]] std::size_t memory_bytes() const {
    std::size_t bytes = 0;
    for_each_field([&bytes](auto, const auto& c) { bytes += c.capacity() * sizeof(c[0]); });
    return bytes;
  }

  /// Applies f to every column (a std::vector of that field's values), in tag order.
  template <class F>
  void for_each_column(F&& f) {
    std::apply([&f](auto&... c) { (f(c), ...); }, data_);
  }

  /// Applies f(tag, column) to every field, in tag order: for writers and checkpoints.
  template <class F>
  void for_each_field(F&& f) const {
    for_each_field_impl(f, std::index_sequence_for<field::GlobalId, Tags...>{});
  }

 private:
  using tags_tuple = std::tuple<field::GlobalId, Tags...>;
  using data_tuple =
      std::tuple<std::vector<field_value_t<field::GlobalId, Dim, T>>, std::vector<field_value_t<Tags, Dim, T>>...>;

  template <class Tag>
  static constexpr std::size_t index_of() {
    constexpr bool match[] = {std::is_same_v<Tag, field::GlobalId>, std::is_same_v<Tag, Tags>...};
    for (std::size_t k = 0; k < sizeof...(Tags) + 1; ++k) {
      if (match[k]) return k;
    }
    return 0;
  }

  template <class Tag>
  auto& column() {
    return std::get<index_of<Tag>()>(data_);
  }

  template <class F, std::size_t... I>
  void for_each_field_impl(F& f, std::index_sequence<I...>) const {
    (f(std::tuple_element_t<I, tags_tuple>{}, std::get<I>(data_)), ...);
  }

  index_t append(global_id_t id, const vector_type& position) {
    for_each_column([](auto& c) {
      using V = typename std::remove_reference_t<decltype(c)>::value_type;
      c.push_back(detail::zero_value<V>());
    });
    const index_t i = size() - 1;
    get<field::GlobalId>(i) = id;
    get<field::Position>(i) = position;
    return i;
  }

  data_tuple data_;
  index_t owned_ = 0;
};

}  // namespace sphmix
