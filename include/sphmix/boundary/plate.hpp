#pragma once
/// \file
/// A rigid plane plate in frictional sliding contact with the particles (Wang et al. 2013,
/// 2014; the paper's eq. 26–28), optionally servo-controlled to a target stress (eq. 29–30),
/// optionally porous (drained): it then pushes only the soil skeleton and lets water through at
/// zero excess pore pressure, removing water that has passed it and accounting for it.
///
/// How d₀ and G are computed in the step: after the velocity kick that precedes the drift,
/// each particle's end-of-step position is predicted from the integrator's drift
/// (Mixture::drift_weight c: x* = x_n + Δt[(1 − c) v_n + c v*]) and the plate
/// is moved to its end-of-step position. G is the vector from x* to its foot on the plate
/// plane, so G·n = −(x* − x_plate)·n with n the plate normal pointing into the material, and
/// d₀ is the contact distance (half a particle spacing: a particle's own extent). A particle
/// is in contact when d₀ + G·n > 0; the normal force F_n = (1 − ς) 2m/Δt² (d₀ + G·n) n
/// removes the fraction (1 − ς) of that penetration within the step (x_{n+1} − x_n =
/// Δt v_n + Δt²/(2m) F). The trial tangential force F′_τ = −2m/Δt² Δu_τ (Δu the step's
/// displacement relative to the plate) would stop sliding; Coulomb's law caps it at ξ|F_n|.
/// The reaction −ΣF acts on the plate; σ_m = Σ F_n·n / A is its measured stress. Used inside
/// a GhostBox the plate is also a mirror plane, and the force its ghosts exert on the owned
/// particles (the traction the plate transmits through the kernel) is added to σ_m.
///
/// Servo (eq. 29): the plate moves along n (into the material) at s = K (σ_g − σ_m) + I, with
/// K = α_cs A Δt/(2 Σm) (Σm the mass of the particles within one spacing of the plate) or 1/Z for
/// a given impedance Z; σ_m is this step's stress, solved together with s (servo_speed). I is
/// an optional integral term (time T_i) and a feed-forward (dσ_g/dt)/k, the rate averaged over
/// a window τ, can be added for a ramped target; docs/model.md ("Servo plate") explains both and how the consolidation set-up
/// chooses Z, T_i and k.

#include <sphmix/boundary/concepts.hpp>
#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/physics/mixture.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sphmix {

/// One row of a plate's history, recorded every step.
template <class T>
struct PlateRecord {
  T time;
  T stress;        ///< measured σ_m [Pa], compressive positive
  T target;        ///< σ_g [Pa]
  T displacement;  ///< plate displacement along n (into the material) since the start [m]
  T velocity;      ///< plate velocity along n [m/s]
};

template <int Dim, Scalar T = double>
class Plate {
 public:
  static constexpr const char* name = "contact plate";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::contact | BoundaryHooks::constrain_predicted | BoundaryHooks::after_step |
      BoundaryHooks::on_reorder;

  struct Options {
    Vec<Dim, T> point = Vec<Dim, T>::Zero();              ///< a point of the plate plane [m]
    Vec<Dim, T> normal = Vec<Dim, T>::UnitY();            ///< unit normal pointing into the material
    T area = T(1);                                        ///< contact area A [m² in 3-D, m per metre in 2-D]
    T contact_distance = T(0.25);                         ///< d₀ [m], usually Δd/2
    T penetration_factor = T(0.01);                       ///< ς ∈ [0, 1)
    T friction = T(0);                                    ///< ξ (Coulomb)
    bool porous = false;                                  ///< drained: acts on soil only, water passes and is removed
    bool servo = false;                                   ///< servo-controlled along the normal
    T servo_gain = T(0.01);                               ///< α_cs (eq. 29), used when servo_impedance is 0
    T servo_impedance = T(0);                             ///< Z [Pa s/m]: v = (σ_g − σ_m)/Z instead of eq. 29's gain; 0 = eq. 29
    T servo_integral_time = T(0);                         ///< T_i [s] of the integral action; 0 = none (eq. 29 as in the paper)
    T servo_integral_band = T(0.3);                       ///< the integral acts while |σ_g − σ_m| ≤ this × |σ_g|
    T servo_stiffness = T(0);                             ///< k [Pa/m]: adds the feed-forward dσ_g/dt / k; 0 = none
    T servo_feed_forward_window = T(0);                   ///< τ [s]: the feed-forward's σ_g rate is its mean over the last τ; 0 = this step's
    std::function<T(T)> target = [](T) { return T(0); };  ///< σ_g(t) [Pa], compressive positive
    Vec<Dim, T> velocity = Vec<Dim, T>::Zero();           ///< prescribed velocity when not servo
  };

  explicit Plate(Options o) : o_(std::move(o)) {
    if (!o_.normal.allFinite() || !(o_.normal.norm() > T(0)) || !o_.point.allFinite())
      throw std::invalid_argument("Plate: needs a finite point and a finite, non-zero normal");
    o_.normal.normalize();
    if (!(o_.penetration_factor >= T(0) && o_.penetration_factor < T(1))) {
      throw std::invalid_argument("Plate: the penetration factor must be in [0, 1)");
    }
    origin_ = o_.point;
  }

  /// Everything about the plate that changes while it runs (for checkpoints): restoring it
  /// into a plate made from the same Options continues the run bit for bit.
  struct State {
    Vec<Dim, T> point = Vec<Dim, T>::Zero();
    Vec<Dim, T> origin = Vec<Dim, T>::Zero();
    Vec<Dim, T> reaction = Vec<Dim, T>::Zero();
    Vec<Dim, T> velocity = Vec<Dim, T>::Zero();
    Vec<Dim, T> ghost_force = Vec<Dim, T>::Zero();
    T stress = T(0);
    T removed_mass = T(0);
    T max_penetration = T(0);
    T servo_integral = T(0);
    T pinned_stress = T(0);  ///< the last step's stress from the pinned particles' drag impulse
    std::vector<PlateRecord<T>> history;
    std::vector<std::pair<index_t, Vec<Dim, T>>> soil_contact, water_contact;  ///< last step's contact Δv/Δt
    std::pair<index_t, index_t> contact_sizes{std::numeric_limits<index_t>::max(), 0};
  };
  [[nodiscard]] State state() const {
    return {o_.point,      origin_,  reaction_, velocity_,     ghost_force_,   stress_,        removed_mass_,
            max_pen_,      integral_, pinned_stress_, history_, soil_contact_, water_contact_, contact_sizes_};
  }
  /// state() without the history. The history only grows, so a snapshot taken every step (the
  /// last good state a blow-up falls back to) needs only its length: copying the whole history
  /// each step made the paper case's 11 669 steps quadratic (≈ 0.7 s of memcpy).
  [[nodiscard]] State state_without_history() const {
    return {o_.point,      origin_,  reaction_, velocity_,     ghost_force_,   stress_,        removed_mass_,
            max_pen_,      integral_, pinned_stress_, {},       soil_contact_, water_contact_, contact_sizes_};
  }
  void set_state(State st) {
    o_.point = st.point;
    origin_ = st.origin;
    reaction_ = st.reaction;
    velocity_ = st.velocity;
    ghost_force_ = st.ghost_force;
    stress_ = st.stress;
    removed_mass_ = st.removed_mass;
    max_pen_ = st.max_penetration;
    integral_ = st.servo_integral;
    pinned_stress_ = st.pinned_stress;
    history_ = std::move(st.history);
    soil_contact_ = std::move(st.soil_contact);
    water_contact_ = std::move(st.water_contact);
    contact_sizes_ = st.contact_sizes;
  }

  /// The last step's contact rows follow a reorder of the particles (new_index[old]), so
  /// that constrain_predicted applies them to the same particles.
  template <class M>
  void on_reorder(const M&, const std::vector<index_t>& soil_new_index, const std::vector<index_t>& water_new_index) {
    for (auto& row : soil_contact_) row.first = soil_new_index.at(row.first);
    for (auto& row : water_contact_) row.first = water_new_index.at(row.first);
  }

  [[nodiscard]] const Options& options() const { return o_; }
  [[nodiscard]] const Vec<Dim, T>& point() const { return o_.point; }
  [[nodiscard]] const std::vector<PlateRecord<T>>& history() const { return history_; }
  /// Force of the particles on the plate in the last step [N, or N/m in 2-D].
  [[nodiscard]] const Vec<Dim, T>& reaction() const { return reaction_; }
  [[nodiscard]] T measured_stress() const { return stress_; }
  /// Velocity of the plate during the last step.
  [[nodiscard]] const Vec<Dim, T>& velocity() const { return velocity_; }

  /// The plate as a mirror plane for ghost particles. Its ghosts are free-slip whatever the
  /// walls around it are: the plate's tangential traction is its contact's (Coulomb friction
  /// ξ, none when ξ = 0), which no-slip ghosts would add to without limit.
  [[nodiscard]] WallPlane<Dim, T> ghost_plane() const { return {o_.point, o_.normal, velocity_, o_.porous, true}; }

  /// Force that the plate's ghosts (halo particles made through plane bit `bit`) exert on the
  /// owned particles through the stress and pressure pair terms, from the current fields.
  template <class M>
  void measure_ghost_force(const M& m, unsigned bit) {
    using vec = Vec<Dim, T>;
    vec total = vec::Zero();
    {
      const auto& x = m.soil.template get<field::Position>();
      const auto& mass = m.soil.template get<field::Mass>();
      const auto& rho = m.soil.template get<field::Density>();
      const auto& s = m.soil.template get<field::EffectiveStress>();
      const T reach = m.kernel.support_radius();
      for (index_t i = 0; i < m.soil.owned_size(); ++i) {
        if ((x[i] - o_.point).dot(o_.normal) >= reach) continue;
        // The pair force of EffectiveStressDivergence (σ′L/ρ² of each side).
        const Mat<Dim, T> si = s[i].template topLeftCorner<Dim, Dim>() * m.soil_correction[i] / (rho[i] * rho[i]);
        m.soil_soil.for_each(i, x, x, [&](const auto& pr) {
          const index_t j = pr.j;
          if (!(m.soil_halo.planes_of(j, m.soil.owned_size()) & bit)) return;
          const Mat<Dim, T> sj = s[j].template topLeftCorner<Dim, Dim>() * m.soil_correction[j] / (rho[j] * rho[j]);
          total += mass[i] * mass[j] * (si + sj) * pr.grad();
        });
      }
    }
    if (!o_.porous) {
      const auto& x = m.water.template get<field::Position>();
      const auto& mass = m.water.template get<field::Mass>();
      const auto& rho = m.water.template get<field::Density>();
      const auto& p = m.water.template get<field::Pressure>();
      const T reach = m.kernel.support_radius();
      for (index_t a = 0; a < m.water.owned_size(); ++a) {
        if ((x[a] - o_.point).dot(o_.normal) >= reach) continue;
        const T pa = p[a] / (rho[a] * rho[a]);
        m.water_water.for_each(a, x, x, [&](const auto& pr) {
          const index_t b = pr.j;
          if (!(m.water_halo.planes_of(b, m.water.owned_size()) & bit)) return;
          const vec g = T(0.5) * (m.water_correction[a] + m.water_correction[b]) * pr.grad();
          total -= mass[a] * mass[b] * (pa + p[b] / (rho[b] * rho[b])) * g;
        });
      }
    }
    ghost_force_ = total;
  }
  [[nodiscard]] T displacement() const { return (o_.point - origin_).dot(o_.normal); }
  /// Water mass removed after passing a porous plate [kg, or kg/m in 2-D].
  [[nodiscard]] T removed_water_mass() const { return removed_mass_; }
  /// Largest penetration beyond d₀ seen after any step, as a fraction of d₀.
  [[nodiscard]] T max_penetration_ratio() const { return max_pen_; }

  /// Water mass still inside the body, weighting each particle by how much of its own extent
  /// (one spacing along n) lies on the material side of the plate. Cumulative outflow (at the
  /// reference density) is (initial mass − this − removed)/ρ̃₀ + removed/ρ̃₀.
  template <class M>
  T water_mass_inside(const M& m) const {
    const auto& x = m.water.template get<field::Position>();
    const auto& mass = m.water.template get<field::Mass>();
    const T width = T(2) * o_.contact_distance;
    T sum = T(0);
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const T g = (x[a] - o_.point).dot(o_.normal);
      sum += mass[a] * std::clamp(g / width + T(0.5), T(0), T(1));
    }
    return sum;
  }

  template <class M>
  void contact(M& m, T dt) {
    const T t_mid = m.time + T(0.5) * dt;
    const T target = o_.target(t_mid);
    T gain = T(0);
    const Vec<Dim, T> vplate = o_.servo ? servo_speed(m, dt, target, gain) * o_.normal : o_.velocity;
    o_.point += dt * vplate;
    Vec<Dim, T> force = Vec<Dim, T>::Zero();
    T fn_sum = T(0);
    soil_contact_.clear();
    water_contact_.clear();
    contact(m.soil, m.x0_soil, m.v0_soil, dt, m.drift_weight, vplate, force, fn_sum, soil_contact_, m.soil_pinned);
    if (!o_.porous)
      contact(m.water, m.x0_water, m.v0_water, dt, m.drift_weight, vplate, force, fn_sum, water_contact_,
              m.water_pinned);
    contact_sizes_ = {m.soil.owned_size(), m.water.owned_size()};
    velocity_ = vplate;
    reaction_ = -(force + ghost_force_);
    contact_stress_ = (fn_sum + ghost_force_.dot(o_.normal)) / o_.area;
    // The pinned particles' share of this step is known after the drag (after_step); until
    // then the last step's stands in for it.
    stress_ = contact_stress_ + pinned_stress_;
    // Integral action only within the band around the target (conditional integration): larger
    // errors are transients (the first wave out and back, the gap closing before the plate
    // touches), which the dashpot term handles, and integrating them winds the plate up into
    // an overshoot. Contact alone is no criterion: the plate also pushes through its ghosts, and
    // a plate held by them only (at 200 kPa in the paper case) drifted with the integral frozen.
    if (o_.servo && o_.servo_integral_time > T(0) && !feeding_forward(m.time + dt) &&
        std::abs(target - stress_) <= o_.servo_integral_band * std::abs(target))
      integral_ += dt * gain / o_.servo_integral_time * (target - stress_);
    history_.push_back({t_mid, stress_, target, displacement(), vplate.dot(o_.normal)});
  }

  /// The contact force of the last step applied to the velocities an integrator predicts
  /// inside this one (the midpoint's v_n + Δt/2 a_n, velocity Verlet's v½ + Δt/2 a_n) over
  /// the `span` they are used for. The contact is a velocity correction at the end of the
  /// step, so it is not in the rates a_n; without this the mid-step strain rate of a row
  /// resting on the plate carries Δt/2 times its unresisted acceleration every step, and a
  /// block that sticks on an incline creeps at a rate ∝ Δt. Last step's force is the
  /// constraint force of a resting or steadily sliding contact to within one step's change.
  /// A servo plate gets the tangential (friction) part only: its normal impulse is mostly the
  /// plate's own advance in that step, which its ghosts (moving with it) already pass to the
  /// row through the kernel; adding it to the mid-step velocities as well made the servo test
  /// chatter (settling 1.5 τ ln 100 instead of 1.06, ±20 % while holding), and so did
  /// projecting the predicted velocities afresh (a second contact solve). The tangential part
  /// alone leaves a sticking block creeping at 1.6 times its elastic bound; both parts hold it.
  /// Skipped for a step after particles were added or removed (the indices changed).
  template <class M>
  void constrain_predicted(M& m, T span) const {
    if (contact_sizes_ != std::pair<index_t, index_t>{m.soil.owned_size(), m.water.owned_size()}) return;
    const Vec<Dim, T> n = o_.normal;
    const T keep_normal = o_.servo ? T(0) : T(1);
    auto apply = [&](auto& set, const std::vector<std::pair<index_t, Vec<Dim, T>>>& rows) {
      auto& v = set.template get<field::Velocity>();
      for (const auto& [i, a] : rows) v[i] += span * (a - (T(1) - keep_normal) * a.dot(n) * n);
    };
    apply(m.soil, soil_contact_);
    apply(m.water, water_contact_);
  }

  template <class M>
  void after_step(M& m, T dt) {
    take_up_pinned_impulse(m, dt);
    // Penetration check (diagnostic: should never exceed what ς allows).
    const auto& xs = m.soil.template get<field::Position>();
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const T pen = o_.contact_distance - (xs[i] - o_.point).dot(o_.normal);
      if (pen > T(0)) max_pen_ = std::max(max_pen_, pen / o_.contact_distance);
    }
    if (!o_.porous) return;
    // Water that has passed the porous plate by its whole extent leaves the body.
    const auto& xw = m.water.template get<field::Position>();
    const auto& mw = m.water.template get<field::Mass>();
    const T limit = -o_.contact_distance;
    T removed = T(0);
    m.water.remove_if([&](index_t a) {
      const bool out = (xw[a] - o_.point).dot(o_.normal) <= limit;
      if (out) removed += mw[a];
      return out;
    });
    removed_mass_ += removed;
  }

 private:
  /// The servo's velocity per unit stress error, K: 1/Z, or eq. 29's α A Δt/(2Σm) with Σm the
  /// mass within one spacing of the plate (0 when there is none).
  template <class M>
  T servo_gain_per_stress(const M& m, T dt) const {
    if (o_.servo_impedance > T(0)) return T(1) / o_.servo_impedance;
    const auto& xs = m.soil.template get<field::Position>();
    const auto& ms = m.soil.template get<field::Mass>();
    T mass = T(0);
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      if ((xs[i] - o_.point).dot(o_.normal) < T(2) * o_.contact_distance) mass += ms[i];
    }
    if (!o_.porous) {
      const auto& xw = m.water.template get<field::Position>();
      const auto& mw = m.water.template get<field::Mass>();
      for (index_t a = 0; a < m.water.owned_size(); ++a) {
        if ((xw[a] - o_.point).dot(o_.normal) < T(2) * o_.contact_distance) mass += mw[a];
      }
    }
    if (mass <= T(0)) return T(0);
    return o_.servo_gain * o_.area * dt / (T(2) * mass);
  }

  /// The plate's speed s along n over this step, solved together with the stress it produces:
  /// s = K (σ_g − σ_m(s)) + I. The contact stress of the step is a known function of s: a
  /// particle whose predicted gap leaves d₀ + G·n = g₀ at s = 0 is pushed with
  /// (1 − ς) m (g₀ + s Δt)/(c Δt² A) when that is positive. Using last step's σ_m instead (the
  /// law taken literally) lags the loop by one step, and its loop gain at the step frequency is
  /// K times the top row's stiffness-per-speed, (1 − ς) ρ_s Δd/(c Δt): 2.7 for the paper case
  /// with the matched gain, so the plate chattered (the first step's stress was 2.6 times the
  /// target, the second's 0). Solved together, that gain is 0 and the first step carries
  /// K Z_row/(1 + K Z_row) of the target. σ_m(s) is increasing and piecewise linear, so the root
  /// is found exactly by walking the particles' activation speeds in order.
  template <class M>
  T servo_speed(const M& m, T dt, T target, T& gain) const {
    gain = servo_gain_per_stress(m, dt);
    if (gain <= T(0)) return T(0);
    const T c = m.drift_weight;
    const T per_speed = (T(1) - o_.penetration_factor) / (c * dt * o_.area);  // × m: stress per unit speed
    // Only particles the plate could reach within the step matter: 4 d₀ is two spacings, far
    // more than any step's travel.
    const T reach = T(4) * o_.contact_distance;
    std::vector<std::pair<T, T>> rows;  // (speed at which the particle comes into contact, stress per speed beyond)
    auto gather = [&](const auto& set, const std::vector<Vec<Dim, T>>& x0, const std::vector<Vec<Dim, T>>& v0) {
      const auto& v = set.template get<field::Velocity>();
      const auto& mass = set.template get<field::Mass>();
      for (index_t i = 0; i < set.owned_size(); ++i) {
        const Vec<Dim, T> xstar = x0[i] + dt * ((T(1) - c) * v0[i] + c * v[i]);
        const T gap = (xstar - o_.point).dot(o_.normal);
        if (gap >= reach) continue;
        rows.emplace_back((gap - o_.contact_distance) / dt, per_speed * mass[i]);
      }
    };
    gather(m.soil, m.x0_soil, m.v0_soil);
    if (!o_.porous) gather(m.water, m.x0_water, m.v0_water);
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    // f(s) = s + K Σ_active b_i (s − s_i) − R, R = K (σ_g − σ_ghost) + I, is continuous and
    // increasing: the root is in the first interval whose linear root lies below the next
    // activation speed.
    // The ghosts' share and the pinned particles' (the last step's of both) are stresses the
    // plate exerts whatever its speed.
    T rhs = gain * (target - ghost_force_.dot(o_.normal) / o_.area - pinned_stress_) + integral_;
    // The feed-forward: σ_g's rate over the window τ ending at the step's end (times before 0
    // count as 0: the load starts there). This step's rate alone (τ = 0) starts the plate at
    // the full quasi-static speed the moment a ramp begins, and a column that has not yet felt
    // the ramp answers that speed with Z times it at once, σ̇_g H/c_u for the matched dashpot:
    // 3.1 kPa on a 64 Pa target in the first step of a 0.2 s ramp in the paper case. Averaged
    // over a round trip 2H/c_u the speed rises and falls over the time the column needs to
    // carry it.
    if (o_.servo_stiffness > T(0)) {
      const T t1 = m.time + dt;
      const T window = std::max(o_.servo_feed_forward_window, dt);
      rhs += (o_.target(t1) - o_.target(std::max(T(0), t1 - window))) / (window * o_.servo_stiffness);
    }
    T slope = T(0), offset = T(0);  // Σ b_i and Σ b_i s_i over the active particles
    for (const auto& [si, bi] : rows) {
      const T root = (rhs + gain * offset) / (T(1) + gain * slope);
      if (root <= si) return root;
      slope += bi;
      offset += bi * si;
    }
    return (rhs + gain * offset) / (T(1) + gain * slope);
  }

  // Whether the feed-forward acts in the step ending at t1 (the target changed within its
  // window). The integral is held then: what the plate lags a ramp by is the column's
  // transient, which the feed-forward's rate already answers, and integrating it as well wound
  // the plate up past the target when the ramp ended (+14.7 % after a 0.2 s ramp in the paper
  // case, against +7.8 % with the integral held).
  bool feeding_forward(T t1) const {
    if (!(o_.servo_stiffness > T(0))) return false;
    const T window = o_.servo_feed_forward_window;
    return o_.target(t1) != o_.target(std::max(T(0), t1 - window));
  }

  template <class Set>
  void contact(Set& set, const std::vector<Vec<Dim, T>>& x0, const std::vector<Vec<Dim, T>>& v0, T dt, T c,
               const Vec<Dim, T>& vplate, Vec<Dim, T>& force, T& fn_sum,
               std::vector<std::pair<index_t, Vec<Dim, T>>>& rows, std::vector<Vec<Dim, T>>& pinned) const {
    auto& v = set.template get<field::Velocity>();
    const auto& mass = set.template get<field::Mass>();
    const T k = T(2) / (dt * dt);
    for (index_t i = 0; i < set.owned_size(); ++i) {
      const Vec<Dim, T> xstar = x0[i] + dt * ((T(1) - c) * v0[i] + c * v[i]);
      const T gn = o_.contact_distance - (xstar - o_.point).dot(o_.normal);  // d₀ + G·n
      if (gn <= T(0)) continue;
      const T fn = (T(1) - o_.penetration_factor) * k * mass[i] * gn;
      Vec<Dim, T> f = fn * o_.normal;
      // Tangential displacement relative to the plate over the step.
      const Vec<Dim, T> du = xstar - x0[i] - dt * vplate;
      const Vec<Dim, T> dut = du - du.dot(o_.normal) * o_.normal;
      Vec<Dim, T> ft = -k * mass[i] * dut;
      const T ftn = ft.norm();
      if (ftn > o_.friction * fn) ft *= (ftn > T(0) ? o_.friction * fn / ftn : T(0));
      f += ft;
      // The force moves the end position by Δx = Δt²/(2m) F, i.e. Δv = Δx/(c Δt). The momentum
      // it delivers in the step is m Δv = F Δt/(2c): that, per unit time, is what the plate
      // measures (for c = ½ it is F itself; velocity Verlet applies the correction in the
      // half kick only, so it delivers F/2 per step while removing the same penetration).
      const Vec<Dim, T> dv = dt * f / (T(2) * c * mass[i]);
      v[i] += dv;
      force += mass[i] * dv / dt;
      fn_sum += mass[i] * dv.dot(o_.normal) / dt;
      rows.emplace_back(i, Vec<Dim, T>(dv / dt));
      if (std::size_t(i) < pinned.size()) pinned[std::size_t(i)] = o_.normal;
    }
  }

  // The momentum the implicit corrections after the contact would have given the particles it
  // pinned, along its normal (Mixture::soil_pinned_impulse): the plate takes it up, so it is
  // part of the force it exerts in the step.
  template <class M>
  void take_up_pinned_impulse(const M& m, T dt) {
    Vec<Dim, T> j = Vec<Dim, T>::Zero();
    auto add = [&](const std::vector<std::pair<index_t, Vec<Dim, T>>>& rows, const auto& impulse) {
      for (const auto& row : rows)
        if (std::size_t(row.first) < impulse.size()) j += impulse[std::size_t(row.first)];
    };
    add(soil_contact_, m.soil_pinned_impulse);
    add(water_contact_, m.water_pinned_impulse);
    // Force on the particles −j/Δt, as the contact's own m Δv/Δt.
    reaction_ += j / dt;
    pinned_stress_ = -j.dot(o_.normal) / dt / o_.area;
    stress_ = contact_stress_ + pinned_stress_;
    if (!history_.empty()) history_.back().stress = stress_;
  }

  Options o_;
  Vec<Dim, T> origin_;
  Vec<Dim, T> reaction_ = Vec<Dim, T>::Zero();
  Vec<Dim, T> velocity_ = Vec<Dim, T>::Zero();
  Vec<Dim, T> ghost_force_ = Vec<Dim, T>::Zero();
  T stress_ = T(0);
  T removed_mass_ = T(0);
  T max_pen_ = T(0);
  T integral_ = T(0);  // the servo's integral term, a velocity [m/s]
  T pinned_stress_ = T(0);   // the stress of the drag impulse on pinned particles, last step
  T contact_stress_ = T(0);  // the contact's and ghosts' stress of the current step
  std::vector<PlateRecord<T>> history_;
  // Contact accelerations of the last step (particle index, Δv/Δt) and the set sizes they
  // belong to, for constrain_predicted.
  std::vector<std::pair<index_t, Vec<Dim, T>>> soil_contact_, water_contact_;
  std::pair<index_t, index_t> contact_sizes_{std::numeric_limits<index_t>::max(), 0};
};

}  // namespace sphmix
