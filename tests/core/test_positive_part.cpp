// The closed-form tensile part S₊ of a symmetric matrix (core/positive_part.hpp) against its
// definition: Eigen's iterative eigen-solver on random matrices of every sign pattern, the
// algebraic identities S₊ − S₋ = S, S₊S₋ = 0, S₊ ⪰ 0 with S₋ = (−S)₊, and the cases where the
// closed forms are most fragile (repeated and nearly repeated eigenvalues, zero, multiples of I).
#include <sphmix/core/positive_part.hpp>

#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphmix;

namespace {

template <int D>
Mat<D, double> reference_positive_part(const Mat<D, double>& s) {
  Eigen::SelfAdjointEigenSolver<Mat<D, double>> es(s);
  Vec<D, double> l = es.eigenvalues();
  for (int k = 0; k < D; ++k) l[k] = std::max(l[k], 0.0);
  return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
}

// A symmetric matrix Q diag(l) Qᵀ with a random rotation Q, symmetric to the last bit (as the
// stresses are: the code stores and updates them symmetrically).
template <int D>
Mat<D, double> with_eigenvalues(const Vec<D, double>& l, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Mat<D, double> a;
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) a(r, c) = g(rng);
  const Eigen::HouseholderQR<Mat<D, double>> qr(a);
  const Mat<D, double> q = qr.householderQ();
  const Mat<D, double> s = q * l.asDiagonal() * q.transpose();
  return 0.5 * (s + s.transpose());
}

template <int D>
double worst_against_reference(double spread, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int n = 0; n < 2000; ++n) {
    Vec<D, double> l;
    for (int k = 0; k < D; ++k) l[k] = 1e5 * u(rng);
    // Cluster two eigenvalues within `spread` of each other (relative to the scale).
    if (spread > 0) l[1] = l[0] + spread * 1e5 * u(rng);
    const Mat<D, double> s = with_eigenvalues<D>(l, rng);
    const Mat<D, double> err = positive_part(s) - reference_positive_part<D>(s);
    worst = std::max(worst, err.cwiseAbs().maxCoeff() / s.cwiseAbs().maxCoeff());
  }
  return worst;
}

template <int D>
void check_identities(const Mat<D, double>& s) {
  const Mat<D, double> plus = positive_part(s);
  const Mat<D, double> minus = positive_part(Mat<D, double>(-s));
  const double scale = std::max(1.0, s.cwiseAbs().maxCoeff());
  CHECK((plus - minus - s).cwiseAbs().maxCoeff() <= 1e-12 * scale);
  CHECK((plus * minus).cwiseAbs().maxCoeff() <= 1e-10 * scale * scale);
  CHECK((plus - plus.transpose()).cwiseAbs().maxCoeff() == 0.0);
  const Eigen::SelfAdjointEigenSolver<Mat<D, double>> es(plus);
  CHECK(es.eigenvalues().minCoeff() >= -1e-12 * scale);
}

}  // namespace

TEST_CASE("positive part: closed forms agree with an iterative eigen-solver", "[core][positive_part]") {
  std::mt19937 rng(2024);
  // Round-off of the stress scale (measured: at most 2.5e-15 of it over these 2 000 matrices a
  // case), for well separated eigenvalues and for two within 1e-9 of the scale of each other,
  // where the cubic's acos is at its least accurate (file comment of the header).
  CHECK(worst_against_reference<2>(0.0, rng) <= 1e-13);
  CHECK(worst_against_reference<3>(0.0, rng) <= 1e-13);
  CHECK(worst_against_reference<2>(1e-9, rng) <= 1e-13);
  CHECK(worst_against_reference<3>(1e-9, rng) <= 1e-13);
}

TEST_CASE("positive part: S+ - S- = S, S+ S- = 0, S+ positive semi-definite", "[core][positive_part]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    check_identities<2>(with_eigenvalues<2>(Vec<2, double>(1e4 * u(rng), 1e4 * u(rng)), rng));
    check_identities<3>(with_eigenvalues<3>(Vec<3, double>(1e4 * u(rng), 1e4 * u(rng), 1e4 * u(rng)), rng));
  }
}

TEST_CASE("positive part: degenerate matrices", "[core][positive_part]") {
  std::mt19937 rng(11);
  CHECK(positive_part(Mat<2, double>::Zero().eval()).isZero(0.0));
  CHECK(positive_part(Mat<3, double>::Zero().eval()).isZero(0.0));
  // Multiples of I: all of S or nothing.
  const Mat<3, double> id = Mat<3, double>::Identity();
  CHECK(positive_part(Mat<3, double>(5.0 * id)) == Mat<3, double>(5.0 * id));
  CHECK(positive_part(Mat<3, double>(-5.0 * id)).isZero(0.0));
  // A double positive eigenvalue and one negative, and the reverse, in a rotated frame: S₊ is
  // λ times the projector on the double plane (on the single axis), whatever the basis chosen.
  for (int n = 0; n < 100; ++n) {
    const Mat<3, double> a = with_eigenvalues<3>(Vec<3, double>(3.0, 3.0, -2.0), rng);
    CHECK((positive_part(a) - reference_positive_part<3>(a)).cwiseAbs().maxCoeff() <= 1e-7 * 3.0);
    const Mat<3, double> b = with_eigenvalues<3>(Vec<3, double>(4.0, -1.0, -1.0), rng);
    CHECK((positive_part(b) - reference_positive_part<3>(b)).cwiseAbs().maxCoeff() <= 1e-7 * 4.0);
  }
  // Uniaxial tension along a coordinate axis (the eigenvectors are the axes).
  Mat<3, double> t = Mat<3, double>::Zero();
  t(2, 2) = 7.0;
  t(0, 0) = -3.0;
  Mat<3, double> expect = Mat<3, double>::Zero();
  expect(2, 2) = 7.0;
  CHECK((positive_part(t) - expect).cwiseAbs().maxCoeff() <= 1e-14 * 7.0);
  // The symmetric eigenvalues are ordered and sum to the trace.
  const Mat<3, double> s = with_eigenvalues<3>(Vec<3, double>(1.0, -2.0, 0.5), rng);
  const Vec<3, double> l = symmetric_eigenvalues(s);
  CHECK(l[0] >= l[1]);
  CHECK(l[1] >= l[2]);
  CHECK(l[0] == Approx(1.0).epsilon(1e-12));
  CHECK(l[1] == Approx(0.5).epsilon(1e-12));
  CHECK(l[2] == Approx(-2.0).epsilon(1e-12));
  CHECK(l.sum() == Approx(s.trace()).epsilon(1e-13));
}
