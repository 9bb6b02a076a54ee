// The two builds of the pair kernel and its gather (pair_kernel.hpp): the loops written once and
// compiled for the baseline instruction set and, on x86-64 with GCC or clang, for AVX2. This file
// is compiled with -fno-math-errno and -fno-trapping-math (src/dem/CMakeLists.txt), which let the
// loops vectorise and change no result.

#include "pair_kernel.hpp"

#include <algorithm>
#include <cmath>

namespace screwflow::dem {

namespace {

#if defined(__GNUC__)
#define SCREWFLOW_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define SCREWFLOW_ALWAYS_INLINE inline
#endif

// The kernel's loop (pair_kernel.hpp), inlined into each build.
template <bool Friction>
SCREWFLOW_ALWAYS_INLINE double kernel_loop(PairBatch& b, int m, const ContactLaw& law_in,
                                           double dt) {
  const ContactLaw law = law_in;
  double mr = 0;
// The simd request is for GCC, which vectorises this loop; clang (the sanitizer build) does not and
// reports the unmet request as a warning, so it gets no request.
#if defined(_OPENMP) && !defined(__clang__)
#pragma omp simd reduction(max : mr)
#endif
  for (int q = 0; q < m; ++q) {
    const double dx = b.dx[q], dy = b.dy[q], dz = b.dz[q];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / r;
    const double n0 = dx * inv, n1 = dy * inv, n2 = dz * inv;
    const double ri = b.ri[q], rj = b.rj[q];
    const double delta = (ri + rj) - r;
    const double ws0 = b.ws0[q], ws1 = b.ws1[q], ws2 = b.ws2[q];
    const double v0 = b.dv0[q] - (ws1 * n2 - ws2 * n1);
    const double v1 = b.dv1[q] - (ws2 * n0 - ws0 * n2);
    const double v2 = b.dv2[q] - (ws0 * n1 - ws1 * n0);
    double f0, f1, f2;
    if (Friction) {
      double x0 = b.h0[q], x1 = b.h1[q], x2 = b.h2[q];
      contact_force_select(law, delta, n0, n1, n2, v0, v1, v2, dt, x0, x1, x2, f0, f1, f2);
      b.h0[q] = x0;
      b.h1[q] = x1;
      b.h2[q] = x2;
    } else {
      const double vn = v0 * n0 + v1 * n1 + v2 * n2;
      const double fn = law.kn * delta - law.gn * vn;
      b.h0[q] = b.h1[q] = b.h2[q] = 0;
      f0 = fn * n0;
      f1 = fn * n1;
      f2 = fn * n2;
    }
    b.f0[q] = f0;
    b.f1[q] = f1;
    b.f2[q] = f2;
    b.t0[q] = n1 * f2 - n2 * f1;
    b.t1[q] = n2 * f0 - n0 * f2;
    b.t2[q] = n0 * f1 - n1 * f0;
    const double rmin = ri < rj ? ri : rj;
    const double ratio = delta / (2.0 * rmin);
    mr = mr > ratio ? mr : ratio;
  }
  return mr;
}

// The gather's loop (pair_kernel.hpp), inlined into each build.
SCREWFLOW_ALWAYS_INLINE void gather_loop(PairBatch& b, int m, const double* vel, const double* omg,
                                         const double* rad, double s) {
#if defined(_OPENMP) && !defined(__clang__)
#pragma omp simd
#endif
  for (int q = 0; q < m; ++q) {
    const int i = b.i[q], j = b.j[q];
    const double ri = rad[i] * s, rj = rad[j] * s;
    b.ri[q] = ri;
    b.rj[q] = rj;
    b.dv0[q] = vel[3 * i] - vel[3 * j];
    b.dv1[q] = vel[3 * i + 1] - vel[3 * j + 1];
    b.dv2[q] = vel[3 * i + 2] - vel[3 * j + 2];
    b.ws0[q] = ri * omg[3 * i] + rj * omg[3 * j];
    b.ws1[q] = ri * omg[3 * i + 1] + rj * omg[3 * j + 1];
    b.ws2[q] = ri * omg[3 * i + 2] + rj * omg[3 * j + 2];
  }
}

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__AVX2__)
#define SCREWFLOW_PAIR_KERNEL_AVX2 1
// The same loops compiled for AVX2 (four pairs at a time). AVX2 without FMA: every operation is
// the same IEEE operation on more lanes (no contraction, as FMA is not enabled), so the results
// are those of the baseline build to the bit.
template <bool Friction>
__attribute__((target("avx2"))) double kernel_avx2(PairBatch& b, int m, const ContactLaw& law,
                                                   double dt) {
  return kernel_loop<Friction>(b, m, law, dt);
}

__attribute__((target("avx2"))) void gather_avx2(PairBatch& b, int m, const double* vel,
                                                 const double* omg, const double* rad, double s) {
  gather_loop(b, m, vel, omg, rad, s);
}
#endif

}  // namespace

template <bool Friction>
double pair_kernel_baseline(PairBatch& b, int m, const ContactLaw& law, double dt) {
  return kernel_loop<Friction>(b, m, law, dt);
}
template double pair_kernel_baseline<true>(PairBatch&, int, const ContactLaw&, double);
template double pair_kernel_baseline<false>(PairBatch&, int, const ContactLaw&, double);

void pair_gather_baseline(PairBatch& b, int m, const double* vel, const double* omg,
                          const double* rad, double s) {
  gather_loop(b, m, vel, omg, rad, s);
}

#ifdef SCREWFLOW_PAIR_KERNEL_AVX2
bool pair_kernel_avx2_built() {
  return true;
}

bool pair_kernel_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

template <bool Friction>
double pair_kernel_avx2(PairBatch& b, int m, const ContactLaw& law, double dt) {
  return kernel_avx2<Friction>(b, m, law, dt);
}

void pair_gather_avx2(PairBatch& b, int m, const double* vel, const double* omg, const double* rad,
                      double s) {
  gather_avx2(b, m, vel, omg, rad, s);
}
#else
bool pair_kernel_avx2_built() {
  return false;
}

bool pair_kernel_has_avx2() {
  return false;
}

template <bool Friction>
double pair_kernel_avx2(PairBatch& b, int m, const ContactLaw& law, double dt) {
  return kernel_loop<Friction>(b, m, law, dt);
}

void pair_gather_avx2(PairBatch& b, int m, const double* vel, const double* omg, const double* rad,
                      double s) {
  gather_loop(b, m, vel, omg, rad, s);
}
#endif
template double pair_kernel_avx2<true>(PairBatch&, int, const ContactLaw&, double);
template double pair_kernel_avx2<false>(PairBatch&, int, const ContactLaw&, double);

}  // namespace screwflow::dem

#undef SCREWFLOW_ALWAYS_INLINE
