#include "control/dsp/polynomial.hpp"

#include <cstddef>

#include <algorithm>

#include <Eigen/Eigenvalues>

namespace ambd::control::poly {

std::complex<double> evaluate(const std::vector<double>& p, std::complex<double> x) {
  std::complex<double> acc = 0.0;
  for (double c : p) acc = acc * x + c;
  return acc;
}

std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> out(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  }
  return out;
}

std::vector<std::complex<double>> roots(const std::vector<double>& p) {
  std::size_t first = 0;
  while (first < p.size() && p[first] == 0.0) ++first;
  if (p.size() - first < 2) return {};
  const auto n = static_cast<Eigen::Index>(p.size() - first - 1);
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    companion(0, j) = -p[first + 1 + static_cast<std::size_t>(j)] / p[first];
  }
  for (Eigen::Index i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, /*computeEigenvectors=*/false);
  const Eigen::VectorXcd& values = solver.eigenvalues();
  return {values.data(), values.data() + values.size()};
}

std::vector<double> from_roots(const std::vector<std::complex<double>>& r) {
  std::vector<std::complex<double>> acc{1.0};
  for (const std::complex<double>& root : r) {
    acc.push_back(0.0);
    for (std::size_t i = acc.size() - 1; i > 0; --i) acc[i] -= root * acc[i - 1];
  }
  std::vector<double> out;
  out.reserve(acc.size());
  for (const std::complex<double>& c : acc) out.push_back(c.real());
  return out;
}

std::vector<double> characteristic(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  if (n == 0) return {1.0};
  const Eigen::MatrixXd h = Eigen::HessenbergDecomposition<Eigen::MatrixXd>(a).matrixH();
  // p[k] = det(x I - H[0..k), [0..k)), coefficients lowest power first while building.
  std::vector<std::vector<double>> p(static_cast<std::size_t>(n) + 1);
  p[0] = {1.0};
  for (Eigen::Index k = 1; k <= n; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const std::vector<double>& prev = p[ku - 1];
    std::vector<double> next(ku + 1, 0.0);
    for (std::size_t i = 0; i < prev.size(); ++i) {  // (x - h_kk) p_{k-1}
      next[i + 1] += prev[i];
      next[i] -= h(k - 1, k - 1) * prev[i];
    }
    double subdiagonal_product = 1.0;
    for (Eigen::Index i = k - 1; i >= 1; --i) {  // - h_ik (prod h_{j,j-1}) p_{i-1}
      subdiagonal_product *= h(i, i - 1);
      const double factor = h(i - 1, k - 1) * subdiagonal_product;
      const std::vector<double>& lower = p[static_cast<std::size_t>(i) - 1];
      for (std::size_t j = 0; j < lower.size(); ++j) next[j] -= factor * lower[j];
    }
    p[ku] = std::move(next);
  }
  std::vector<double> out = p.back();
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace ambd::control::poly
