// A constrained operator rejects a kernel without support_radius() at the call, and the
// diagnostic names the unsatisfied requirement (g++: "the required expression
// 'k.support_radius()' is invalid"; clang: "'k.support_radius()' would be invalid").
// EXPECT-ERROR: SmoothingKernel
// EXPECT-ERROR: k.support_radius()
#include <sphmix/neighbour/brute_force.hpp>
#include <sphmix/operators/sph.hpp>

#include <vector>

struct KernelWithoutSupport {
  static constexpr int dim = 2;
  using scalar_type = double;
  [[nodiscard]] double h() const { return 1.0; }
#ifdef SPHMIX_META_CONTROL
  [[nodiscard]] double support_radius() const { return 2.0; }
#endif
  [[nodiscard]] double value(double /*r*/) const { return 0.0; }
  [[nodiscard]] double dW_dr(double /*r*/) const { return 0.0; }
  [[nodiscard]] sphmix::Vec<2, double> gradient(const sphmix::Vec<2, double>& /*xij*/, double /*r*/) const {
    return sphmix::Vec<2, double>::Zero();
  }
};

void misuse() {
  const KernelWithoutSupport kernel;
  sphmix::BruteForceSearch<2> search(2.0);
  const std::vector<sphmix::Vec<2, double>> x(1, sphmix::Vec<2, double>::Zero());
  const std::vector<double> volume(1, 1.0);
  const std::vector<double> f(1, 1.0);
  std::vector<double> out;
  sphmix::interpolate(kernel, search, x, volume, f, out);
}
