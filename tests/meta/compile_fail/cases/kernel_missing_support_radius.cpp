// check_smoothing_kernel names the missing member in one sentence.
// EXPECT-ERROR: SmoothingKernel: the type must define 'support_radius()' returning the radius beyond which W = 0
#include <sphmix/kernel/concepts.hpp>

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

static_assert(sphmix::check_smoothing_kernel<KernelWithoutSupport>());
