// The only file that includes GSL: the reference eigen solver of the eigen method, built on
// gsl_eigen_nonsymmv. Left eigenvectors come from a second solve on J^T (they are the right
// eigenvectors of J^T), so each vector is GSL's own rather than derived from an inverse.
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>

#include <algorithm>
#include <array>
#include <complex>
#include <mutex>
#include <string>

#include "eigen_common.h"
#include "vrf/core/error.h"
#include "vrf/orientation/eigen_method.h"

namespace vrf::orientation {
namespace {

/// GSL's default handler aborts the process; errors are reported through return codes instead.
void disableGslAbort() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

/// GSL objects for one 3x3 solve, owned per thread so concurrent calls never share them.
class Workspace {
 public:
  Workspace()
      : work_(gsl_eigen_nonsymmv_alloc(3)),
        a_(gsl_matrix_alloc(3, 3)),
        values_(gsl_vector_complex_alloc(3)),
        vectors_(gsl_matrix_complex_alloc(3, 3)) {
    if (!work_ || !a_ || !values_ || !vectors_) throw InternalError("GSL: cannot allocate an eigen workspace");
  }
  ~Workspace() {
    gsl_matrix_complex_free(vectors_);
    gsl_vector_complex_free(values_);
    gsl_matrix_free(a_);
    gsl_eigen_nonsymmv_free(work_);
  }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  /// Eigenvalues and (real parts of) right eigenvectors of m.
  void solve(const Mat3d& m, std::array<std::complex<double>, 3>& values, std::array<Vec3d, 3>& vectors) {
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 3; ++c)
        gsl_matrix_set(a_, r, c, m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)));
    const int status = gsl_eigen_nonsymmv(a_, values_, vectors_, work_);
    if (status != GSL_SUCCESS)
      throw InternalError(std::string("GSL gsl_eigen_nonsymmv failed: ") + gsl_strerror(status));
    for (std::size_t k = 0; k < 3; ++k) {
      const gsl_complex v = gsl_vector_complex_get(values_, k);
      values[k] = {GSL_REAL(v), GSL_IMAG(v)};
      for (std::size_t r = 0; r < 3; ++r)
        vectors[k][static_cast<Eigen::Index>(r)] = GSL_REAL(gsl_matrix_complex_get(vectors_, r, k));
    }
  }

 private:
  gsl_eigen_nonsymmv_workspace* work_;
  gsl_matrix* a_;
  gsl_vector_complex* values_;
  gsl_matrix_complex* vectors_;
};

Workspace& threadWorkspace() {
  thread_local Workspace workspace;
  return workspace;
}

/// Index of the eigenvalue nearest to `target` (real) among `values`, preferring real ones.
std::size_t nearestReal(const std::array<std::complex<double>, 3>& values, double target) {
  std::size_t best = 0;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < 3; ++k) {
    const double d = std::abs(values[k] - std::complex<double>(target, 0.0));
    if (d < bestDistance) {
      best = k;
      bestDistance = d;
    }
  }
  return best;
}

Vec3d unitCanonical(const Vec3d& v) { return canonicalSign(v.normalized()); }

}  // namespace

EigenAnalysis analyzeGsl(const Mat3d& j) {
  disableGslAbort();
  EigenAnalysis e;
  Mat3d jn;
  if (!detail::scaledDeviator(j, e, jn)) return e;
  std::array<std::complex<double>, 3> values;
  std::array<Vec3d, 3> right;
  std::array<std::complex<double>, 3> leftValues;
  std::array<Vec3d, 3> left;
  Workspace& ws = threadWorkspace();
  ws.solve(jn, values, right);
  ws.solve(jn.transpose(), leftValues, left);

  // GSL returns real eigenvalues of its real Schur form with an imaginary part of exactly zero.
  const auto complexCount = std::count_if(values.begin(), values.end(),
                                          [](const std::complex<double>& v) { return v.imag() != 0.0; });
  if (complexCount == 0) {
    std::array<double, 3> l{values[0].real(), values[1].real(), values[2].real()};
    std::sort(l.begin(), l.end(), std::greater<>());
    e.flakeCase = FlakeCase::Case1;
    e.normal = unitCanonical(left[nearestReal(leftValues, l[2])]);
    for (std::size_t k = 0; k < 3; ++k) e.realEigenvalues[k] = l[k] * e.devNorm;
    e.lambdaReal = e.realEigenvalues[2];
    return e;
  }
  const auto realIt = std::find_if(values.begin(), values.end(),
                                   [](const std::complex<double>& v) { return v.imag() == 0.0; });
  if (realIt == values.end()) throw InternalError("GSL: a real 3x3 matrix without a real eigenvalue");
  const auto realIndex = static_cast<std::size_t>(realIt - values.begin());
  const double lr = realIt->real();
  e.flakeCase = lr > 0.0 ? FlakeCase::Case3 : FlakeCase::Case2;
  e.axis = unitCanonical(right[realIndex]);
  e.normal = unitCanonical(left[nearestReal(leftValues, lr)]);
  e.lambdaReal = lr * e.devNorm;
  e.mu = -0.5 * e.lambdaReal;
  e.nu = std::abs(values[(realIndex + 1) % 3].imag()) * e.devNorm;
  return e;
}

}  // namespace vrf::orientation
