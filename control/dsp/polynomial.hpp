#pragma once
// Real polynomials for analysis-time design code (discretisation, section pairing). They allocate;
// never call them per control period.
#include <complex>
#include <vector>

#include <Eigen/Core>

namespace ambd::control::poly {

// Every function here takes and returns coefficients highest power first, p[0] x^n + ... + p[n],
// the order of numpy.polyval and of the ContinuousTf numerator/denominator.

/// p(x) by Horner's rule. An empty p is the zero polynomial.
[[nodiscard]] std::complex<double> evaluate(const std::vector<double>& p, std::complex<double> x);

/// The product a(x) b(x).
[[nodiscard]] std::vector<double> multiply(const std::vector<double>& a,
                                           const std::vector<double>& b);

/// The roots of p (leading zero coefficients are ignored: they do not raise the degree), from
/// the eigenvalues of the companion matrix. A real polynomial's complex roots come out as exact
/// conjugate pairs (Eigen's real Schur form); trailing zero coefficients give roots at 0.
[[nodiscard]] std::vector<std::complex<double>> roots(const std::vector<double>& p);

/// The monic polynomial prod (x - r_i). The roots must be closed under conjugation; the
/// rounding-level imaginary parts of the product are dropped.
[[nodiscard]] std::vector<double> from_roots(const std::vector<std::complex<double>>& r);

/// det(x I - A), monic, of a square matrix: Hessenberg reduction (orthogonal, so well
/// conditioned) and the determinant recurrence of the Hessenberg form. Unlike the product over
/// eigenvalues this stays accurate for defective matrices (repeated poles, integrators).
[[nodiscard]] std::vector<double> characteristic(const Eigen::MatrixXd& a);

}  // namespace ambd::control::poly
