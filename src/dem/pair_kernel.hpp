#pragma once
// The particle-particle contact kernel over a batch of touching pairs (System::pair_forces): the
// batch is a set of contiguous arrays, one a quantity, and the law is evaluated with no branch, so
// that the compiler vectorises the loop (two pairs at a time on x86-64's baseline SSE2, four with
// AVX2). The loops are compiled in pair_kernel.cpp, in two builds, each callable on its own (the
// tests compare them); System::pair_forces takes the AVX2 build where the processor has it.

#include "pair_batch.hpp"
#include "screwflow/dem/contact.hpp"

namespace screwflow::dem {

// Forces of pairs 0 .. m-1 of b by contact_force() (Friction: the law has mu > 0 and k_t > 0;
// otherwise the histories are zeroed), the same operations in the same order, so bit-identical
// to it. The contact-point velocity is v = (v_i - v_j) - (R_i w_i + R_j w_j) x n, the overlap
// delta = (R_i + R_j) - r. Returns the largest delta / (2 min(R_i, R_j)). The baseline
// instruction set's build.
template <bool Friction>
double pair_kernel_baseline(PairBatch& b, int m, const ContactLaw& law, double dt);

// Pass 2's gather for pairs 0 .. m-1 of b (slots b.i, b.j): R = base radius * scale, v_i - v_j
// and R_i w_i + R_j w_j, from the slot arrays (3 per slot). The baseline build.
void pair_gather_baseline(PairBatch& b, int m, const double* vel, const double* omg,
                          const double* rad, double s);

// Whether this binary holds an AVX2 build (x86-64 with GCC or clang, not already compiled for
// AVX2), and whether it does and this processor runs it.
bool pair_kernel_avx2_built();
bool pair_kernel_has_avx2();

// The same two loops compiled for AVX2: the same results to the bit (no FMA). Call only where
// pair_kernel_has_avx2(); without an AVX2 build they are the baseline build.
template <bool Friction>
double pair_kernel_avx2(PairBatch& b, int m, const ContactLaw& law, double dt);
void pair_gather_avx2(PairBatch& b, int m, const double* vel, const double* omg, const double* rad,
                      double s);

}  // namespace screwflow::dem
