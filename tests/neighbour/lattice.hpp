// Shared set-up of the neighbour tests: square and cubic lattices of spacing dx, each point
// moved by up to ±jitter·dx per axis (seeded, so every run sees the same set).
#pragma once

#include <sphmix/core/types.hpp>

#include <random>
#include <vector>

namespace sphmix::test {

template <int D>
std::vector<Vec<D, double>> jittered_lattice(int n_side, double dx, double jitter, unsigned seed,
                                             Vec<D, double> origin = Vec<D, double>::Zero()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<Vec<D, double>> x;
  const int nz = D == 3 ? n_side : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n_side; ++j)
      for (int i = 0; i < n_side; ++i) {
        Vec<D, double> p;
        p[0] = i * dx + u(rng) * dx;
        p[1] = j * dx + u(rng) * dx;
        if constexpr (D == 3) p[2] = k * dx + u(rng) * dx;
        x.push_back(origin + p);
      }
  return x;
}

}  // namespace sphmix::test
