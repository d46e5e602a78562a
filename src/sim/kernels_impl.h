#pragma once
// The kernels of kernels.h, written once over a lane type L (lanes.h, lanes_x86.h) and its
// scalar companion S (the same Tag, one lane) for what is left over. Included by one
// translation unit per SIMD target, compiled with that target's flags; everything here is
// a template on the target's own types or has internal linkage, so nothing compiled for a
// wide target can stand in for baseline code at link time.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/kernels.h"
#include "sim/lanes.h"
#include "sim/random.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace floc {

/// The scalar lane type with the kernels' memory operations (see lanes_x86.h).
template <class Tag>
struct ScalarKernelLanes : BasicScalarLanes<Tag> {
  using V = double;
  using M = bool;
  struct Rec {
    double x, y, z;
  };
  static constexpr bool kMaskedRows = false;
  static constexpr bool kRecordForces = false;
  static V loadu(const double* p) { return *p; }
  static void storeu(double* p, V v) { *p = v; }
  static void gather_differences(const double* rec, const int* i, const int* j, V& dx, V& dy,
                                 V& dz) {
    const double* a = rec + 4 * static_cast<std::ptrdiff_t>(i[0]);
    const double* b = rec + 4 * static_cast<std::ptrdiff_t>(j[0]);
    dx = a[0] - b[0];
    dy = a[1] - b[1];
    dz = a[2] - b[2];
  }
  static void store_records(V x, V y, V z, double* out) {
    out[0] = x;
    out[1] = y;
    out[2] = z;
    out[3] = 0;
  }
  static void load_records(const double* in, V& x, V& y, V& z) {
    x = in[0];
    y = in[1];
    z = in[2];
  }
  static Rec rec_load(const double* p) { return {p[0], p[1], p[2]}; }
  static void rec_store(double* p, Rec r) {
    p[0] = r.x;
    p[1] = r.y;
    p[2] = r.z;
  }
  static Rec rec_add(Rec a, Rec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  static Rec rec_sub(Rec a, Rec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  static unsigned mask_bits(M m) { return m ? 1u : 0u; }
  static unsigned greater_bits(const int* ids, int i) { return ids[0] > i ? 1u : 0u; }
  static int compress_ids(unsigned keep, const int* ids, int* out) {
    out[0] = ids[0];
    return static_cast<int>(keep);
  }
  static void copy_doubles(const double* from, double* to) { *to = *from; }
  static void copy_ids(const int* from, int* to) { *to = *from; }
  static void count_ids(int k, int* to) { *to = k; }
};

namespace {

inline double* record(double* base, int k) {
  return base + 4 * static_cast<std::ptrdiff_t>(k);
}
inline const double* record(const double* base, int k) {
  return base + 4 * static_cast<std::ptrdiff_t>(k);
}

template <class L, class S>
void pack_range(const double* x, const double* y, const double* z, int a0, int a1, double* out) {
  int i = a0;
  for (; i + L::kWidth <= a1; i += L::kWidth)
    L::store_records(L::loadu(x + i), L::loadu(y + i), L::loadu(z + i), record(out, i));
  for (; i < a1; ++i) S::store_records(x[i], y[i], z[i], record(out, i));
}

template <class L, class S>
void unpack_range(const double* in, int a0, int a1, double* x, double* y, double* z) {
  int i = a0;
  for (; i + L::kWidth <= a1; i += L::kWidth) {
    typename L::V vx, vy, vz;
    L::load_records(record(in, i), vx, vy, vz);
    L::storeu(x + i, vx);
    L::storeu(y + i, vy);
    L::storeu(z + i, vz);
  }
  for (; i < a1; ++i) S::load_records(record(in, i), x[i], y[i], z[i]);
}

// Pairs [q, q1) in groups of L::kWidth, as far as whole groups go; returns where it stopped.
// Each group: the pairs' differences (as records where the lanes have kRecordForces, else
// in x, y, z lanes), minimum image, |r|^2, the law, the forces stored as records; then, with
// `react`, each reaction subtracted from its partner, one pair after another. Both forms do
// each pair's IEEE operations of norm2 and repulsion_over_r3, so they give the same bits.
template <class L, bool react>
int forces_in_groups(const int* pi, const int* pj, int q, int q0, int q1, int limit, int sink,
                     const PairLaw& law, const double* p, double* g, double* s) {
  using V = typename L::V;
  const V box = L::set(law.box), half = L::set(law.box / 2), cutoff2 = L::set(law.cutoff2),
          strength = L::set(law.strength);
  for (; q + L::kWidth <= q1; q += L::kWidth) {
    double* gq = record(g, q - q0);
    if constexpr (L::kRecordForces) {
      V d[4];
      L::difference_records(p, pi + q, pj + q, d);
      for (V& r : d) r = minimum_image<L>(r, box, half);  // w = 0 stays 0
      const V r2 = L::record_norms(d);
      L::store_scaled_records(d, repulsion_over_r3<L>(r2, L::lt(r2, cutoff2), strength), gq);
    } else {
      V dx, dy, dz;
      L::gather_differences(p, pi + q, pj + q, dx, dy, dz);
      dx = minimum_image<L>(dx, box, half);
      dy = minimum_image<L>(dy, box, half);
      dz = minimum_image<L>(dz, box, half);
      const V r2 = norm2<L>(dx, dy, dz);
      const V f = repulsion_over_r3<L>(r2, L::lt(r2, cutoff2), strength);
      L::store_records(L::mul(f, dx), L::mul(f, dy), L::mul(f, dz), gq);
    }
    if constexpr (react)
      for (int l = 0; l < L::kWidth; ++l) {
        const int j = pj[q + l];
        double* sj = record(s, j < limit ? j : sink + l);
        L::rec_store(sj, L::rec_sub(L::rec_load(sj), L::rec_load(record(gq, l))));
      }
  }
  return q;
}

template <class L, class S>
void forces_and_reactions(const int* pi, const int* pj, int q0, int q1, int limit, int sink,
                          const PairLaw& law, const double* p, double* g, double* s) {
  const int q = forces_in_groups<L, true>(pi, pj, q0, q0, q1, limit, sink, law, p, g, s);
  forces_in_groups<S, true>(pi, pj, q, q0, q1, limit, sink, law, p, g, s);
}

// The forces alone: without the reactions' stores in the way, the out-of-order core overlaps
// the square roots and divisions of several groups.
template <class L, class S>
void pair_forces(const int* pi, const int* pj, int q0, int q1, const PairLaw& law, const double* p,
                 double* g) {
  const int q = forces_in_groups<L, false>(pi, pj, q0, q0, q1, 0, 0, law, p, g, nullptr);
  forces_in_groups<S, false>(pi, pj, q, q0, q1, 0, 0, law, p, g, nullptr);
}

template <class L>
void add_rows(const int* first, int a0, int a1, int q0, const double* g, double* s,
              bool many_rows) {
  int a = a0;
  if constexpr (L::kMaskedRows) {
    // Many rows: eight agents at a time, one unpredictable branch per eight rows instead of
    // one per row (fewer rows: the plain loop below is faster, its branches learnt). The
    // same additions in the same order either way.
    for (; many_rows && a + 8 <= a1; a += 8) {
      double* sum[8];
      const double* row[8];
      int len[8];
      for (int l = 0; l < 8; ++l) {
        sum[l] = record(s, a + l);
        row[l] = record(g, first[a + l] - q0);
        len[l] = first[a + l + 1] - first[a + l];
      }
      L::add_rows_masked(sum, row, len);
    }
  } else {
    (void)many_rows;
  }
  for (; a < a1; ++a) {
    typename L::Rec sum = L::rec_load(record(s, a));
    for (int k = first[a]; k < first[a + 1]; ++k)
      sum = L::rec_add(sum, L::rec_load(record(g, k - q0)));
    L::rec_store(record(s, a), sum);
  }
}

// Each agent's sum from the stored forces of every pair: first those of the pairs it is
// second in (subtracted), then those of its own (added), each in pair order. Each sum is
// written once, so no agent's update waits for another's.
template <class L>
void gather_rows(const int* first, const int* first_incoming, const int* incoming, int a0, int a1,
                 const double* g, double* s) {
  for (int a = a0; a < a1; ++a) {
    typename L::Rec sum = L::rec_load(record(s, a));
    for (int e = first_incoming[a]; e < first_incoming[a + 1]; ++e)
      sum = L::rec_sub(sum, L::rec_load(record(g, incoming[e])));
    for (int k = first[a]; k < first[a + 1]; ++k) sum = L::rec_add(sum, L::rec_load(record(g, k)));
    L::rec_store(record(s, a), sum);
  }
}

template <class L>
int scan_cell(const CellScan& c, int cell) {
  using V = typename L::V;
  constexpr int W = L::kWidth;
  if (c.cell_start[cell] == c.cell_start[cell + 1]) return 0;
  // The stencil's members copied once into one contiguous list of candidates, W at a time
  // (the lists have spare entries; the next cell overwrites the excess).
  int m = 0;
  const int* stencil = c.stencil + static_cast<std::ptrdiff_t>(cell) * c.stencil_size;
  for (int e = 0; e < c.stencil_size; ++e) {
    const int k0 = c.cell_start[stencil[e]], end = c.cell_start[stencil[e] + 1];
    for (int k = k0; k < end; k += W) {
      const int at = m + (k - k0);
      L::copy_doubles(c.x + k, c.cand_x + at);
      L::copy_doubles(c.y + k, c.cand_y + at);
      L::copy_doubles(c.z + k, c.cand_z + at);
      if (c.slots)
        L::count_ids(k, c.cand_id + at);
      else
        L::copy_ids(c.members + k, c.cand_id + at);
    }
    m += end - k0;
  }
  // Each member's row: W candidates at a time, the kept ones compressed into the row in
  // order. Branch-free: whether a candidate is within reach is as good as random. Writes
  // past a full row land in its spare entries (the row is then redone larger).
  const V box = L::set(c.box), half = L::set(c.box / 2), reach2 = L::set(c.reach2);
  int longest = 0;
  for (int k = c.cell_start[cell]; k < c.cell_start[cell + 1]; ++k) {
    const int i = c.slots ? k : c.members[k];
    int* out = c.rows + static_cast<std::ptrdiff_t>(i) * c.row_stride;
    const V xi = L::set(c.x[k]), yi = L::set(c.y[k]), zi = L::set(c.z[k]);
    int n = 0;
    for (int t = 0; t < m; t += W) {
      const V dx = minimum_image<L>(L::sub(xi, L::loadu(c.cand_x + t)), box, half);
      const V dy = minimum_image<L>(L::sub(yi, L::loadu(c.cand_y + t)), box, half);
      const V dz = minimum_image<L>(L::sub(zi, L::loadu(c.cand_z + t)), box, half);
      const unsigned live = m - t >= W ? (1u << W) - 1u : (1u << (m - t)) - 1u;
      const unsigned keep = L::mask_bits(L::lt(norm2<L>(dx, dy, dz), reach2)) &
                            L::greater_bits(c.cand_id + t, i) & live;
      n += L::compress_ids(keep, c.cand_id + t, out + (n < c.capacity ? n : c.capacity));
    }
    c.row_count[i] = n;
    longest = n > longest ? n : longest;
  }
  return longest;
}

// The elementwise loops: plain loops, vectorised by the compiler for the target this file is
// compiled for. `omp simd` vouches that the arrays do not overlap and makes the max
// reduction legal; every operation is elementwise and max is exact, so the bits are those of
// one agent at a time.
template <class S>
void propel(int i0, int i1, double v0, double inv_tau, ConstXyz v, Xyz heading, Xyz a) {
  const double* __restrict vxs = v.x, * __restrict vys = v.y, * __restrict vzs = v.z;
  double* __restrict hxs = heading.x, * __restrict hys = heading.y, * __restrict hzs = heading.z;
  double* __restrict ax = a.x, * __restrict ay = a.y, * __restrict az = a.z;
#pragma omp simd
  for (int i = i0; i < i1; ++i) {
    const double vx = vxs[i], vy = vys[i], vz = vzs[i];
    const double speed = S::sqrt(vx * vx + vy * vy + vz * vz);
    const bool moving = speed > 0;  // a stopped agent keeps its previous heading
    const double inv_speed = 1 / (moving ? speed : 1.0);
    const double ux = moving ? vx * inv_speed : hxs[i];
    const double uy = moving ? vy * inv_speed : hys[i];
    const double uz = moving ? vz * inv_speed : hzs[i];
    hxs[i] = ux;
    hys[i] = uy;
    hzs[i] = uz;
    const double relax = (v0 - speed) * inv_tau;
    ax[i] = ux * relax;
    ay[i] = uy * relax;
    az[i] = uz * relax;
  }
}

template <class S>
double midpoint_state(int i0, int i1, double h, double box, ConstXyz x, ConstXyz v, ConstXyz a,
                      Xyz x_mid, Xyz v_mid) {
  double m = 0;
#pragma omp simd reduction(max : m)
  for (int i = i0; i < i1; ++i) {
    x_mid.x[i] = wrap_step<S>(x.x[i] + h * v.x[i], box);
    x_mid.y[i] = wrap_step<S>(x.y[i] + h * v.y[i], box);
    x_mid.z[i] = wrap_step<S>(x.z[i] + h * v.z[i], box);
    const double wx = v.x[i] + h * a.x[i];
    const double wy = v.y[i] + h * a.y[i];
    const double wz = v.z[i] + h * a.z[i];
    v_mid.x[i] = wx;
    v_mid.y[i] = wy;
    v_mid.z[i] = wz;
    const double w2 = wx * wx + wy * wy + wz * wz;
    m = w2 > m ? w2 : m;
  }
  return m;
}

template <class S>
double full_step(int i0, int i1, double dt, double box, ConstXyz u, ConstXyz a, Xyz x, Xyz v) {
  const double* __restrict ux = u.x, * __restrict uy = u.y, * __restrict uz = u.z;
  const double* __restrict ax = a.x, * __restrict ay = a.y, * __restrict az = a.z;
  double* __restrict px = x.x, * __restrict py = x.y, * __restrict pz = x.z;
  double* __restrict vx = v.x, * __restrict vy = v.y, * __restrict vz = v.z;
  double m = 0;
#pragma omp simd reduction(max : m)
  for (int i = i0; i < i1; ++i) {
    const double nx = px[i] + dt * ux[i];
    const double ny = py[i] + dt * uy[i];
    const double nz = pz[i] + dt * uz[i];
    const double nvx = vx[i] + dt * ax[i];
    const double nvy = vy[i] + dt * ay[i];
    const double nvz = vz[i] + dt * az[i];
    // p - p is 0 for finite p and NaN for inf or NaN.
    const double probe = (nx + ny + nz) + (nvx + nvy + nvz);
    const bool finite = probe - probe == 0.0;
    const double wx = wrap_step<S>(nx, box), wy = wrap_step<S>(ny, box), wz = wrap_step<S>(nz, box);
    px[i] = wx;
    py[i] = wy;
    pz[i] = wz;
    vx[i] = nvx;
    vy[i] = nvy;
    vz[i] = nvz;
    const bool ok = finite && in_box<S>(wx, box) && in_box<S>(wy, box) && in_box<S>(wz, box);
    const double v2 = ok ? nvx * nvx + nvy * nvy + nvz * nvz : __builtin_inf();
    m = v2 > m ? v2 : m;
  }
  return m;
}

// Philox4x32-10 (random.cpp) of B counters at once. Each 32-bit word sits in a
// 64-bit lane, so that a round is the target's 32 x 32 -> 64 bit multiply, shifts, masks and
// xors with no shuffles; integer arithmetic gives the same bits on every target.

// p = M * (low 32 bits of x) for lanes of 64 bits: the x86 widening multiply (pmuludq)
// where the target has it, which the compiler does not find on its own.
#if defined(__AVX512F__)
using MulLane = __m512i;
// The zero-masked form with every lane on: GCC 12's _mm512_mul_epu32 passes an undefined
// vector that -Wuninitialized reports once the call is inlined deep enough.
inline MulLane mul_lo32(MulLane m, MulLane x) {
  return _mm512_maskz_mul_epu32(static_cast<__mmask8>(0xFF), m, x);
}
inline MulLane splat(std::uint64_t v) {
  return _mm512_set1_epi64(static_cast<long long>(v));
}
#elif defined(__AVX2__)
using MulLane = __m256i;
inline MulLane mul_lo32(MulLane m, MulLane x) {
  return _mm256_mul_epu32(m, x);
}
inline MulLane splat(std::uint64_t v) {
  return _mm256_set1_epi64x(static_cast<long long>(v));
}
#elif defined(__SSE2__)
using MulLane = __m128i;
inline MulLane mul_lo32(MulLane m, MulLane x) {
  return _mm_mul_epu32(m, x);
}
inline MulLane splat(std::uint64_t v) {
  return _mm_set1_epi64x(static_cast<long long>(v));
}
#endif

// Counters (c0, c1, id[l], c3) of B lanes -> Philox's four output words per lane.
template <int B>
inline void philox_block(const std::uint32_t* __restrict id, std::uint32_t c0, std::uint32_t c1,
                         std::uint32_t c3, std::uint32_t key0, std::uint32_t key1,
                         std::uint64_t* __restrict x0, std::uint64_t* __restrict x1,
                         std::uint64_t* __restrict x2, std::uint64_t* __restrict x3) {
  constexpr std::uint64_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u, kLow = 0xFFFFFFFFu;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
#if defined(__SSE2__)
  // Rounds outside, vectors inside: the vectors' rounds are independent chains, which the
  // CPU overlaps (one chain waits on its multiplies' latency).
  constexpr int kWidth = static_cast<int>(sizeof(MulLane) / sizeof(std::uint64_t));
  constexpr int kChains = B / kWidth;
  static_assert(B % kWidth == 0);
  using U = std::uint64_t __attribute__((vector_size(sizeof(MulLane))));
  using U32 = std::uint32_t __attribute__((vector_size(sizeof(MulLane) / 2)));
  const MulLane m0 = splat(kM0), m1 = splat(kM1);
  const U low = reinterpret_cast<U>(splat(kLow));
  U w0[kChains], w1[kChains], w2[kChains], w3[kChains];
  for (int c = 0; c < kChains; ++c) {
    U32 ids;
    __builtin_memcpy(&ids, id + c * kWidth, sizeof ids);
    w0[c] = reinterpret_cast<U>(splat(c0));
    w1[c] = reinterpret_cast<U>(splat(c1));
    w2[c] = __builtin_convertvector(ids, U);
    w3[c] = reinterpret_cast<U>(splat(c3));
  }
  std::uint32_t k0 = key0, k1 = key1;
  for (int round = 0; round < 10; ++round) {
    const U kk0 = reinterpret_cast<U>(splat(k0)), kk1 = reinterpret_cast<U>(splat(k1));
    for (int c = 0; c < kChains; ++c) {
      const U p0 = reinterpret_cast<U>(mul_lo32(m0, reinterpret_cast<MulLane>(w0[c])));
      const U p1 = reinterpret_cast<U>(mul_lo32(m1, reinterpret_cast<MulLane>(w2[c])));
      // Words 1 and 3 keep the product's high half until the end: only their low 32 bits
      // go into words 0 and 2, whose high bits the multiply ignores.
      w0[c] = (p1 >> 32) ^ w1[c] ^ kk0;
      w2[c] = (p0 >> 32) ^ w3[c] ^ kk1;
      w1[c] = p1;
      w3[c] = p0;
    }
    k0 += kW0;
    k1 += kW1;
  }
  for (int c = 0; c < kChains; ++c) {
    w0[c] &= low;
    w1[c] &= low;
    w2[c] &= low;
    w3[c] &= low;
    __builtin_memcpy(x0 + c * kWidth, &w0[c], sizeof(U));
    __builtin_memcpy(x1 + c * kWidth, &w1[c], sizeof(U));
    __builtin_memcpy(x2 + c * kWidth, &w2[c], sizeof(U));
    __builtin_memcpy(x3 + c * kWidth, &w3[c], sizeof(U));
  }
#else
  std::uint64_t k0 = key0, k1 = key1;
  for (int l = 0; l < B; ++l) {
    x0[l] = c0;
    x1[l] = c1;
    x2[l] = id[l];
    x3[l] = c3;
  }
  for (int round = 0; round < 10; ++round) {
    for (int l = 0; l < B; ++l) {
      const std::uint64_t p0 = kM0 * x0[l], p1 = kM1 * x2[l];  // x0, x2 < 2^32
      const std::uint64_t n0 = (p1 >> 32) ^ x1[l] ^ k0, n2 = (p0 >> 32) ^ x3[l] ^ k1;
      x1[l] = p1 & kLow;
      x3[l] = p0 & kLow;
      x0[l] = n0;
      x2[l] = n2;
    }
    k0 = (k0 + kW0) & kLow;
    k1 = (k1 + kW1) & kLow;
  }
#endif
}

// An integer below 2^52 as a double, exactly: its bits under the exponent of 2^52.
inline double small_to_double(std::uint64_t v) {
  return __builtin_bit_cast(double, v | 0x4330000000000000u) - 4503599627370496.0;
}

// noise_direction() of random.cpp from one call's Philox words, the same operations: the
// candidate (r0, r1) where it falls inside the unit disc, else (r2, r3); false when neither.
template <class S>
inline bool direction(std::uint64_t r0, std::uint64_t r1, std::uint64_t r2, std::uint64_t r3,
                      double& x, double& y, double& z) {
  const double a1 = noise_coordinate(small_to_double(r0));
  const double a2 = noise_coordinate(small_to_double(r1));
  const double b1 = noise_coordinate(small_to_double(r2));
  const double b2 = noise_coordinate(small_to_double(r3));
  const double sa = a1 * a1 + a2 * a2, sb = b1 * b1 + b2 * b2;
  const bool first = sa < 1;
  const double v1 = first ? a1 : b1, v2 = first ? a2 : b2, sum = first ? sa : sb;
  const bool good = sum < 1;
  const double root = 2 * S::sqrt(good ? 1 - sum : 1.0);
  x = v1 * root;
  y = v2 * root;
  z = 1 - 2 * sum;
  return good;
}

// Draw `draw` for the B agents of ids id[0, B): each lane's kick direction in d*, and
// bad[l] = 1 where the lane's point was rejected (else 0).
template <class S, int B>
inline void draw_block(const std::uint32_t* __restrict id, std::uint32_t draw, const NoiseKey& key,
                       double* __restrict dx, double* __restrict dy, double* __restrict dz,
                       std::uint64_t* __restrict bad) {
  const auto step = static_cast<std::uint64_t>(key.step);
  alignas(64) std::uint64_t x0[B], x1[B], x2[B], x3[B];
  philox_block<B>(id, static_cast<std::uint32_t>(step), static_cast<std::uint32_t>(step >> 32),
                  (key.purpose << 24) | draw, static_cast<std::uint32_t>(key.seed),
                  static_cast<std::uint32_t>(key.seed >> 32), x0, x1, x2, x3);
#pragma omp simd
  for (int l = 0; l < B; ++l) {
    double x, y, z;
    bad[l] = direction<S>(x0[l], x1[l], x2[l], x3[l], x, y, z) ? 0u : 1u;
    dx[l] = x;
    dy[l] = y;
    dz[l] = z;
  }
}

// Draw 0 for the B consecutive agents from storage index `first`: the accepted kicks added
// in vector form, the rejected agents appended to pending[kept...]; returns the new kept.
template <class S, int B>
inline int first_draw_block(std::uint32_t first, const NoiseKey& key, const int* ids, double scale,
                            Xyz a, std::uint32_t* pending, int kept) {
  alignas(64) std::uint32_t id[B];
  if (ids)
    for (int l = 0; l < B; ++l) id[l] = static_cast<std::uint32_t>(ids[first + l]);
  else
    for (int l = 0; l < B; ++l) id[l] = first + static_cast<std::uint32_t>(l);
  alignas(64) double dx[B], dy[B], dz[B];
  alignas(64) std::uint64_t bad[B];
  draw_block<S, B>(id, 0, key, dx, dy, dz, bad);
  double* __restrict ax = a.x + first;
  double* __restrict ay = a.y + first;
  double* __restrict az = a.z + first;
#pragma omp simd
  for (int l = 0; l < B; ++l) {
    ax[l] = bad[l] ? ax[l] : ax[l] + scale * dx[l];
    ay[l] = bad[l] ? ay[l] : ay[l] + scale * dy[l];
    az[l] = bad[l] ? az[l] : az[l] + scale * dz[l];
  }
  // The rejected lanes as bits, then their agents in order: about 1 lane in 5.
  static_assert(B <= 64);
  std::uint64_t rejected = 0;
  for (int l = 0; l < B; ++l) rejected |= bad[l] << l;
  for (; rejected != 0; rejected &= rejected - 1)
    pending[kept++] = first + static_cast<std::uint32_t>(__builtin_ctzll(rejected));
  return kept;
}

// Draw `draw` of the agents at storage indices idx[0, count), B at a time: each accepted one
// gets its kick; the others are written to idx[0, returned) for the next draw.
template <class S, int B>
int noise_draw(std::uint32_t* idx, int count, std::uint32_t draw, const NoiseKey& key,
               const int* ids, double scale, Xyz a) {
  int kept = 0;
  for (int b = 0; b < count; b += B) {
    const int n = std::min(B, count - b);
    alignas(64) std::uint32_t id[B];
    for (int l = 0; l < B; ++l) {
      const std::uint32_t i = idx[b + (l < n ? l : 0)];
      id[l] = ids ? static_cast<std::uint32_t>(ids[i]) : i;
    }
    alignas(64) double dx[B], dy[B], dz[B];
    alignas(64) std::uint64_t bad[B];
    draw_block<S, B>(id, draw, key, dx, dy, dz, bad);
    for (int l = 0; l < n; ++l) {
      const std::uint32_t i = idx[b + l];
      if (!bad[l]) {
        a.x[i] += scale * dx[l];
        a.y[i] += scale * dy[l];
        a.z[i] += scale * dz[l];
      } else {
        idx[kept++] = i;  // kept <= b + l: the slot was read already
      }
    }
  }
  return kept;
}

// Draw 0 takes the agents in consecutive blocks of kNoiseBlock, then kNoiseTailBlock, then
// the last few gathered into one block of kNoiseTailBlock; draw 1 (the 1 agent in 22
// rejected by draw 0) gathered in blocks of kNoiseTailBlock.
constexpr int kNoiseBlock = 32, kNoiseTailBlock = 8;

template <class S>
void add_noise(int i0, int i1, const NoiseKey& key, const int* ids, double scale, Xyz a) {
  if (i1 <= i0) return;
  thread_local std::vector<std::uint32_t> pending;
  pending.resize(static_cast<std::size_t>(i1 - i0));
  std::uint32_t* const p = pending.data();
  // Draw 0 of the agents after the last whole small block first, into pending[0, tail), so
  // that the whole blocks append their rejected agents behind them.
  auto i = static_cast<std::uint32_t>(i0);
  const auto whole = static_cast<std::uint32_t>(i1 - (i1 - i0) % kNoiseTailBlock);
  int count = 0;
  for (auto k = whole; k < static_cast<std::uint32_t>(i1); ++k) p[count++] = k;
  count = noise_draw<S, kNoiseTailBlock>(p, count, 0, key, ids, scale, a);
  for (; i + kNoiseBlock <= whole; i += kNoiseBlock)
    count = first_draw_block<S, kNoiseBlock>(i, key, ids, scale, a, p, count);
  for (; i < whole; i += kNoiseTailBlock)
    count = first_draw_block<S, kNoiseTailBlock>(i, key, ids, scale, a, p, count);
  // Draw 1 of the rejected, then the few left (1 agent in 470) one at a time.
  count = noise_draw<S, kNoiseTailBlock>(p, count, 1, key, ids, scale, a);
  for (int k = 0; k < count; ++k) {
    const std::uint32_t agent = p[k];
    const std::uint32_t id = ids ? static_cast<std::uint32_t>(ids[agent]) : agent;
    const auto u = noise_direction(key.seed, key.step, id, static_cast<RandomPurpose>(key.purpose));
    a.x[agent] += scale * u[0];
    a.y[agent] += scale * u[1];
    a.z[agent] += scale * u[2];
  }
}

}  // namespace

/// The table of one target: L its lanes, S its scalar lanes.
template <class L, class S>
constexpr SimdKernels make_kernels() {
  return {&pack_range<L, S>, &unpack_range<L, S>, &forces_and_reactions<L, S>,
          &add_rows<L>,      &pair_forces<L, S>,  &gather_rows<L>,
          &scan_cell<L>,     &propel<S>,          &midpoint_state<S>,
          &full_step<S>,     &add_noise<S>};
}

}  // namespace floc
