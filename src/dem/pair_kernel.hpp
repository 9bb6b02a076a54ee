#pragma once
// The particle-particle contact kernel over a batch of touching pairs (System::pair_forces): the
// batch is a set of contiguous arrays, one a quantity, and the law is evaluated with no branch, so
// that the compiler vectorises the loop (two pairs at a time on x86-64's baseline SSE2).

#include <algorithm>
#include <cmath>

#include "pair_batch.hpp"
#include "screwflow/dem/contact.hpp"

namespace screwflow::dem {

#if defined(__GNUC__)
#define SCREWFLOW_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define SCREWFLOW_ALWAYS_INLINE inline
#endif

// Forces of pairs 0 .. m-1 of b by contact_force() (Friction: the law has mu > 0 and k_t > 0;
// otherwise the histories are zeroed), the same operations in the same order, so bit-identical
// to it. The contact-point velocity is v = (v_i - v_j) - (R_i w_i + R_j w_j) x n, the overlap
// delta = (R_i + R_j) - r. Returns the largest delta / (2 min(R_i, R_j)). For the baseline
// instruction set; pair_kernel() below picks a wider one where the processor has it.
template <bool Friction>
SCREWFLOW_ALWAYS_INLINE double pair_kernel_generic(PairBatch& b, int m, const ContactLaw& law_in,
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

// Pass 2's gather for pairs 0 .. m-1 of b (slots b.i, b.j): R = base radius * scale, v_i - v_j
// and R_i w_i + R_j w_j, from the slot arrays (3 per slot).
SCREWFLOW_ALWAYS_INLINE void pair_gather_generic(PairBatch& b, int m, const double* vel,
                                                 const double* omg, const double* rad, double s) {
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

// The same loop compiled for AVX2 (four pairs at a time) on x86-64, chosen at run time. AVX2
// without FMA: every operation is the same IEEE operation on more lanes (no contraction, as FMA
// is not enabled), so the results are those of pair_kernel_generic to the bit.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__AVX2__)
#define SCREWFLOW_PAIR_KERNEL_AVX2 1
template <bool Friction>
__attribute__((target("avx2"))) double pair_kernel_avx2(PairBatch& b, int m, const ContactLaw& law,
                                                        double dt) {
  return pair_kernel_generic<Friction>(b, m, law, dt);
}

__attribute__((target("avx2"))) inline void pair_gather_avx2(PairBatch& b, int m, const double* vel,
                                                             const double* omg, const double* rad,
                                                             double s) {
  pair_gather_generic(b, m, vel, omg, rad, s);
}

inline bool pair_kernel_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

inline void pair_gather(PairBatch& b, int m, const double* vel, const double* omg,
                        const double* rad, double s) {
#ifdef SCREWFLOW_PAIR_KERNEL_AVX2
  if (pair_kernel_has_avx2()) return pair_gather_avx2(b, m, vel, omg, rad, s);
#endif
  pair_gather_generic(b, m, vel, omg, rad, s);
}

template <bool Friction>
double pair_kernel(PairBatch& b, int m, const ContactLaw& law, double dt) {
#ifdef SCREWFLOW_PAIR_KERNEL_AVX2
  if (pair_kernel_has_avx2()) return pair_kernel_avx2<Friction>(b, m, law, dt);
#endif
  return pair_kernel_generic<Friction>(b, m, law, dt);
}

}  // namespace screwflow::dem

#undef SCREWFLOW_ALWAYS_INLINE
