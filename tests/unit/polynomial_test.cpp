#include "control/dsp/polynomial.hpp"

#include <algorithm>
#include <complex>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>

namespace ambd::control {
namespace {

TEST(Polynomial, EvaluateAndMultiply) {
  const std::vector<double> p{2.0, -3.0, 1.0};  // 2x^2 - 3x + 1
  EXPECT_DOUBLE_EQ(poly::evaluate(p, 2.0).real(), 3.0);
  const std::vector<double> q{1.0, 1.0};  // x + 1
  const std::vector<double> pq = poly::multiply(p, q);
  ASSERT_EQ(pq.size(), 4u);
  EXPECT_EQ(pq, (std::vector<double>{2.0, -1.0, -2.0, 1.0}));
}

TEST(Polynomial, RootsAndBackAgain) {
  // (x - 0.5)(x + 2)(x^2 - 2x + 5): roots 0.5, -2, 1 +- 2j.
  const std::vector<double> p =
      poly::multiply(poly::multiply({1.0, -0.5}, {1.0, 2.0}), {1.0, -2.0, 5.0});
  std::vector<std::complex<double>> r = poly::roots(p);
  ASSERT_EQ(r.size(), 4u);
  const auto has = [&](std::complex<double> want) {
    return std::any_of(r.begin(), r.end(), [&](auto x) { return std::abs(x - want) < 1e-12; });
  };
  EXPECT_TRUE(has(0.5));
  EXPECT_TRUE(has(-2.0));
  EXPECT_TRUE(has({1.0, 2.0}));
  EXPECT_TRUE(has({1.0, -2.0}));
  const std::vector<double> back = poly::from_roots(r);
  ASSERT_EQ(back.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(back[i], p[i], 1e-12);
  // Leading zeros do not add roots; trailing zeros are roots at 0.
  EXPECT_EQ(poly::roots(std::vector<double>{0.0, 0.0, 1.0, 0.0}).size(), 1u);
  EXPECT_EQ(poly::roots(std::vector<double>{3.0}).size(), 0u);
}

TEST(Polynomial, CharacteristicOfADefectiveMatrixIsExact) {
  // A Jordan block with eigenvalue 1 (the ZOH of a double integrator): (x - 1)^3 exactly,
  // where a product over computed eigenvalues would be off by ~1e-5 in the roots.
  Eigen::MatrixXd a(3, 3);
  a << 1, 0.1, 0.2, 0, 1, 0.3, 0, 0, 1;
  const std::vector<double> p = poly::characteristic(a);
  const std::vector<double> want{1.0, -3.0, 3.0, -1.0};
  ASSERT_EQ(p.size(), want.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], want[i], 1e-14);
  // A general matrix: the coefficients are -trace, the sum of principal 2x2 minors, -det.
  Eigen::MatrixXd b(3, 3);
  b << 2, -1, 0.5, 3, 0.25, -2, 1, 4, -1;
  const std::vector<double> q = poly::characteristic(b);
  const double minors = (b(0, 0) * b(1, 1) - b(0, 1) * b(1, 0)) +
                        (b(0, 0) * b(2, 2) - b(0, 2) * b(2, 0)) +
                        (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1));
  EXPECT_NEAR(q[1], -b.trace(), 1e-13);
  EXPECT_NEAR(q[2], minors, 1e-13);
  EXPECT_NEAR(q[3], -b.determinant(), 1e-13);
}

}  // namespace
}  // namespace ambd::control
