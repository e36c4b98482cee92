#pragma once
// Fortran BLAS routines that the nonlinear solver calls directly
// (Debian OpenBLAS, through LAPACK::LAPACK). Declared by hand like lapack.hpp: the Fortran
// ABI passes everything by pointer; hidden string lengths are appended for CHARACTER arguments.
//
// blas_single_threaded(): OpenBLAS runs its own thread pool; the solver calls BLAS from
// inside its OpenMP threads (one call per block of rows or per Fourier mode), so BLAS must not
// start threads of its own (oversubscription, and OpenBLAS serialises concurrent threaded
// calls). The function is looked up weakly: with a BLAS other than OpenBLAS it does nothing.
#include <complex>
#include <cstddef>

extern "C" {
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc, std::size_t, std::size_t);
void zgemv_(const char* trans, const int* m, const int* n, const std::complex<double>* alpha,
            const std::complex<double>* a, const int* lda, const std::complex<double>* x, const int* incx,
            const std::complex<double>* beta, std::complex<double>* y, const int* incy, std::size_t);
void openblas_set_num_threads(int) __attribute__((weak));
}

namespace hinflow::numerics {

/// Makes OpenBLAS (if it is the BLAS in use) run every call in the calling thread.
inline void blas_single_threaded() {
  if (openblas_set_num_threads) openblas_set_num_threads(1);
}

}  // namespace hinflow::numerics
