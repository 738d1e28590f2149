#pragma once
/// \file
/// Frequency and damping of a sampled, decaying oscillation y(t) about zero: what the step-load
/// verification reads from the ringing of a suddenly loaded column.
///
/// - Zero crossings are located by linear interpolation between samples of opposite sign.
/// - The frequency is 1/(2τ), τ the least-squares slope of the crossing times against their
///   index: every half period contributes, and a constant phase offset does not bias it.
/// - The amplitude of each half cycle is the largest |y| between consecutive crossings; the
///   logarithmic decrement per period is δ = −2 × (slope of ln A against the half-cycle index),
///   a least-squares fit, so it is the mean decay rate rather than one noisy ratio. The damping
///   ratio follows as ζ = δ/√(4π² + δ²).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix::verification {

struct OscillationFit {
  std::vector<double> crossings;   ///< zero-crossing times [s]
  std::vector<double> amplitudes;  ///< largest |y| of each complete half cycle
  double frequency = 0;            ///< [Hz]
  double log_decrement = 0;        ///< δ per period [-]
  [[nodiscard]] double damping_ratio() const {
    return log_decrement / std::sqrt(4 * std::numbers::pi * std::numbers::pi + log_decrement * log_decrement);
  }
};

namespace detail {
/// Least-squares slope of y against 0, 1, 2, ...
inline double index_slope(std::span<const double> y) {
  const double n = double(y.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double x = double(k);
    sx += x;
    sy += y[k];
    sxx += x * x;
    sxy += x * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
}  // namespace detail

/// Fits the oscillation of samples (t[k], y[k]), t increasing, from time `from` on. Needs at
/// least three zero crossings (two half cycles); throws std::invalid_argument otherwise.
inline OscillationFit fit_oscillation(std::span<const double> t, std::span<const double> y, double from = 0.0) {
  if (t.size() != y.size()) throw std::invalid_argument("fit_oscillation: t and y differ in length");
  OscillationFit f;
  std::vector<std::size_t> at;  // sample index just after each crossing
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k - 1] < from) continue;
    const bool change = (y[k - 1] < 0 && y[k] >= 0) || (y[k - 1] >= 0 && y[k] < 0);
    if (!change) continue;
    const double s = y[k - 1] / (y[k - 1] - y[k]);
    f.crossings.push_back(t[k - 1] + s * (t[k] - t[k - 1]));
    at.push_back(k);
  }
  if (f.crossings.size() < 3) {
    throw std::invalid_argument("fit_oscillation: fewer than three zero crossings after t = " + std::to_string(from) +
                                " s (found " + std::to_string(f.crossings.size()) + ")");
  }
  f.frequency = 1.0 / (2.0 * detail::index_slope(f.crossings));
  std::vector<double> log_amp;
  for (std::size_t c = 0; c + 1 < at.size(); ++c) {
    double a = 0;
    for (std::size_t k = at[c]; k < at[c + 1]; ++k) a = std::max(a, std::abs(y[k]));
    f.amplitudes.push_back(a);
    log_amp.push_back(std::log(a));
  }
  f.log_decrement = log_amp.size() >= 2 ? -2.0 * detail::index_slope(log_amp) : 0.0;
  return f;
}

}  // namespace sphmix::verification
