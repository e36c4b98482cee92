#pragma once
// Fortran LAPACK routines that hinflow calls directly (Debian liblapack / OpenBLAS).
// Declared by hand: the Fortran ABI passes everything by pointer; hidden string
// lengths are appended for CHARACTER arguments.
#include <complex>
#include <cstddef>

extern "C" {
void zgeev_(const char* jobvl, const char* jobvr, const int* n, std::complex<double>* a, const int* lda,
            std::complex<double>* w, std::complex<double>* vl, const int* ldvl, std::complex<double>* vr,
            const int* ldvr, std::complex<double>* work, const int* lwork, double* rwork, int* info,
            std::size_t, std::size_t);
void zggev_(const char* jobvl, const char* jobvr, const int* n, std::complex<double>* a, const int* lda,
            std::complex<double>* b, const int* ldb, std::complex<double>* alpha, std::complex<double>* beta,
            std::complex<double>* vl, const int* ldvl, std::complex<double>* vr, const int* ldvr,
            std::complex<double>* work, const int* lwork, double* rwork, int* info, std::size_t, std::size_t);
}
