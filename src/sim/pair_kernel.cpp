#include "sim/pair_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__AVX512F__)
// GCC 12 warns that the undefined upper lanes its own intrinsics start from
// (_mm512_undefined_pd) may be used uninitialised; they never are.
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#endif

namespace floc {
namespace {

#if defined(__AVX512F__)
// Eight packed records (x y z w) <-> three vectors of eight x, y, z.
//   to_lanes: r[l] = records l and l + 4 side by side (l = 0..3).
//   from_lanes: the records 0..7 (w = 0).
struct Transpose8 {
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);

  void to_lanes(const __m512d r[4], __m512d& x, __m512d& y, __m512d& z) const {
    const __m512d xz01 = _mm512_unpacklo_pd(r[0], r[1]), y01 = _mm512_unpackhi_pd(r[0], r[1]);
    const __m512d xz23 = _mm512_unpacklo_pd(r[2], r[3]), y23 = _mm512_unpackhi_pd(r[2], r[3]);
    x = _mm512_permutex2var_pd(xz01, lo, xz23);
    y = _mm512_permutex2var_pd(y01, lo, y23);
    z = _mm512_permutex2var_pd(xz01, hi, xz23);
  }
  void from_lanes(__m512d x, __m512d y, __m512d z, __m256d out[8]) const {
    const __m512d zero = _mm512_setzero_pd();
    const __m512d xy_even = _mm512_unpacklo_pd(x, y), xy_odd = _mm512_unpackhi_pd(x, y);
    const __m512d z_even = _mm512_unpacklo_pd(z, zero), z_odd = _mm512_unpackhi_pd(z, zero);
    const __m512d g04 = _mm512_permutex2var_pd(xy_even, lo, z_even);
    const __m512d g26 = _mm512_permutex2var_pd(xy_even, hi, z_even);
    const __m512d g15 = _mm512_permutex2var_pd(xy_odd, lo, z_odd);
    const __m512d g37 = _mm512_permutex2var_pd(xy_odd, hi, z_odd);
    out[0] = _mm512_castpd512_pd256(g04);
    out[1] = _mm512_castpd512_pd256(g15);
    out[2] = _mm512_castpd512_pd256(g26);
    out[3] = _mm512_castpd512_pd256(g37);
    out[4] = _mm512_extractf64x4_pd(g04, 1);
    out[5] = _mm512_extractf64x4_pd(g15, 1);
    out[6] = _mm512_extractf64x4_pd(g26, 1);
    out[7] = _mm512_extractf64x4_pd(g37, 1);
  }
};
#endif

}  // namespace

void pack(const Vec3Array& from, int a0, int a1, Packed3& to) {
  const double *x = from.x.data(), *y = from.y.data(), *z = from.z.data();
  double* out = to.data();
  int i = a0;
#if defined(__AVX512F__)
  const Transpose8 t;
  for (; i + 8 <= a1; i += 8) {
    __m256d r[8];
    t.from_lanes(_mm512_loadu_pd(x + i), _mm512_loadu_pd(y + i), _mm512_loadu_pd(z + i), r);
    for (int l = 0; l < 8; ++l)
      _mm256_storeu_pd(out + 4 * static_cast<std::ptrdiff_t>(i + l), r[l]);
  }
#endif
  for (; i < a1; ++i) {
    double* o = out + 4 * static_cast<std::ptrdiff_t>(i);
    o[0] = x[i];
    o[1] = y[i];
    o[2] = z[i];
    o[3] = 0;
  }
}

void pack_agents(const Vec3Array& from, const int* ids, int count, Packed3& to) {
  double* out = to.data();
  for (int e = 0; e < count; ++e) {
    const auto i = static_cast<std::size_t>(ids[e]);
    double* o = out + 4 * i;
    o[0] = from.x[i];
    o[1] = from.y[i];
    o[2] = from.z[i];
    o[3] = 0;
  }
}

void unpack(const Packed3& from, int a0, int a1, Vec3Array& to) {
  double *x = to.x.data(), *y = to.y.data(), *z = to.z.data();
  const double* in = from.data();
  int i = a0;
#if defined(__AVX512F__)
  const Transpose8 t;
  for (; i + 8 <= a1; i += 8) {
    const double* p = in + 4 * static_cast<std::ptrdiff_t>(i);
    __m512d r[4];
    for (int l = 0; l < 4; ++l)
      r[l] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(p + 4 * l)),
                                _mm256_loadu_pd(p + 4 * (l + 4)), 1);
    __m512d vx, vy, vz;
    t.to_lanes(r, vx, vy, vz);
    _mm512_storeu_pd(x + i, vx);
    _mm512_storeu_pd(y + i, vy);
    _mm512_storeu_pd(z + i, vz);
  }
#endif
  for (; i < a1; ++i) {
    const double* p = in + 4 * static_cast<std::ptrdiff_t>(i);
    x[i] = p[0];
    y[i] = p[1];
    z[i] = p[2];
  }
}

namespace {

// One pair, the reference for the vector code: the force on i from j, stored as pair q's
// and subtracted from slot `j_sum` (j's own, or the sink).
inline void pair_force(int i, int j, int j_sum, const PairLaw& law, double half, const double* p,
                       double* g, double* s, int q) {
  const double* a = p + 4 * static_cast<std::ptrdiff_t>(i);
  const double* b = p + 4 * static_cast<std::ptrdiff_t>(j);
  const double dx = minimum_image(a[0] - b[0], law.box, half);
  const double dy = minimum_image(a[1] - b[1], law.box, half);
  const double dz = minimum_image(a[2] - b[2], law.box, half);
  const double r2 = dx * dx + dy * dy + dz * dz;
  // Beyond R (but inside the list's skin) the force is exactly zero; r2 -> 1 avoids 0/0.
  const bool inside = r2 < law.cutoff2;
  const double safe = inside ? r2 : 1.0;
  const double f = inside ? law.strength / (safe * std::sqrt(safe)) : 0.0;
  const double fx = f * dx, fy = f * dy, fz = f * dz;
  double* gq = g + 4 * static_cast<std::ptrdiff_t>(q);
  gq[0] = fx;
  gq[1] = fy;
  gq[2] = fz;
  double* sj = s + 4 * static_cast<std::ptrdiff_t>(j_sum);
  sj[0] -= fx;
  sj[1] -= fy;
  sj[2] -= fz;
}

// The forces of pairs [q0, q1) of (pi, pj), stored at g (pair q at g + 4 (q - q0)) and
// subtracted from their second members' sums, or from a sink slot when the second member is
// `limit` or later (lane l of a group of eight uses sink + l, so that these subtractions do
// not wait on each other).
void forces_and_reactions(const int* pi, const int* pj, int q0, int q1, int limit, int sink,
                          const PairLaw& law, const double* p, double* g, double* s) {
  const double half = law.box / 2;
  int q = q0;
#if defined(__AVX512F__)
  // First every pair's force, and its reaction on the partner: eight pairs at a time, their
  // eight differences (one 256-bit load per agent) transposed into x, y and z vectors, the
  // forces computed lane by lane exactly as pair_force() does, transposed back, stored, and
  // subtracted from the partners one pair after another.
  const __m512d box = _mm512_set1_pd(law.box), up = _mm512_set1_pd(half),
                down = _mm512_set1_pd(-half), cutoff2 = _mm512_set1_pd(law.cutoff2),
                strength = _mm512_set1_pd(law.strength), one = _mm512_set1_pd(1.0);
  const Transpose8 t;
  auto at = [](const double* base, int k) { return base + 4 * static_cast<std::ptrdiff_t>(k); };
  for (; q + 8 <= q1; q += 8) {
    const int* i = pi + q;
    const int* j = pj + q;
    __m512d d[4];
    for (int l = 0; l < 4; ++l) {
      const __m256d e = _mm256_sub_pd(_mm256_loadu_pd(at(p, i[l])), _mm256_loadu_pd(at(p, j[l])));
      const __m256d f =
          _mm256_sub_pd(_mm256_loadu_pd(at(p, i[l + 4])), _mm256_loadu_pd(at(p, j[l + 4])));
      d[l] = _mm512_insertf64x4(_mm512_castpd256_pd512(e), f, 1);  // lanes l | l + 4
    }
    __m512d dx, dy, dz;
    t.to_lanes(d, dx, dy, dz);
    // minimum_image(): d - L above L/2, d + L below -L/2 (exclusive, both from the same d).
    auto image = [&](__m512d v) {
      const __mmask8 above = _mm512_cmp_pd_mask(v, up, _CMP_GT_OQ);
      const __mmask8 below = _mm512_cmp_pd_mask(v, down, _CMP_LT_OQ);
      const __m512d w = _mm512_mask_sub_pd(v, above, v, box);
      return _mm512_mask_add_pd(w, below, v, box);
    };
    dx = image(dx);
    dy = image(dy);
    dz = image(dz);
    const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __mmask8 inside = _mm512_cmp_pd_mask(r2, cutoff2, _CMP_LT_OQ);
    const __m512d safe = _mm512_mask_blend_pd(inside, one, r2);
    const __m512d f =
        _mm512_maskz_div_pd(inside, strength, _mm512_mul_pd(safe, _mm512_sqrt_pd(safe)));
    const __m512d fx = _mm512_mul_pd(f, dx), fy = _mm512_mul_pd(f, dy), fz = _mm512_mul_pd(f, dz);
    __m256d pf[8];  // back to one (fx fy fz 0) per pair
    t.from_lanes(fx, fy, fz, pf);
    for (int l = 0; l < 8; ++l) {
      _mm256_storeu_pd(g + 4 * static_cast<std::ptrdiff_t>(q - q0 + l), pf[l]);
      double* sj = s + 4 * static_cast<std::ptrdiff_t>(j[l] < limit ? j[l] : sink + l);
      _mm256_storeu_pd(sj, _mm256_sub_pd(_mm256_loadu_pd(sj), pf[l]));
    }
  }
#endif
  for (; q < q1; ++q)
    pair_force(pi[q], pj[q], pj[q] < limit ? pj[q] : sink, law, half, p, g, s, q - q0);
}

// add_listed_pair_forces() for one block of agents [a0, a1); `g` holds its pairs' forces.
// `many_rows`: too many rows for the branch predictor to learn their lengths.
void add_block(const int* first, const int* pi, const int* pj, int a0, int a1, int limit, int sink,
               const PairLaw& law, const double* p, double* g, double* s, bool many_rows) {
  const int q0 = first[a0];
  forces_and_reactions(pi, pj, q0, first[a1], limit, sink, law, p, g, s);
  // Then each agent's own pairs, its sum in registers. Every reaction on agent k comes from a
  // pair of an earlier agent, so it was already subtracted: k's terms are added in pair order.
  int a = a0;
#if defined(__AVX512F__)
  // Many rows: eight agents at a time, their k-th pairs added together (masked for rows
  // shorter than k), k up to the longest of the eight rows: one unpredictable branch per
  // eight rows instead of one per row. (Fewer rows: the plain loop below is faster, its
  // branches learnt.) The same additions in the same order either way.
  for (; many_rows && a + 8 <= a1; a += 8) {
    __m256d sum[8];
    const double* row[8];
    int len[8], longest = 0;
    for (int l = 0; l < 8; ++l) {
      sum[l] = _mm256_loadu_pd(s + 4 * static_cast<std::ptrdiff_t>(a + l));
      row[l] = g + 4 * static_cast<std::ptrdiff_t>(first[a + l] - q0);
      len[l] = first[a + l + 1] - first[a + l];
      longest = std::max(longest, len[l]);
    }
    for (int k = 0; k < longest; ++k)
      for (int l = 0; l < 8; ++l) {
        const __mmask8 live = k < len[l] ? 0xf : 0;
        sum[l] =
            _mm256_mask_add_pd(sum[l], live, sum[l], _mm256_maskz_loadu_pd(live, row[l] + 4 * k));
      }
    for (int l = 0; l < 8; ++l)
      _mm256_storeu_pd(s + 4 * static_cast<std::ptrdiff_t>(a + l), sum[l]);
  }
#else
  (void)many_rows;
#endif
  for (; a < a1; ++a) {
    double* sa = s + 4 * static_cast<std::ptrdiff_t>(a);
    double sx = sa[0], sy = sa[1], sz = sa[2];
    for (int k = first[a]; k < first[a + 1]; ++k) {
      const double* f = g + 4 * static_cast<std::ptrdiff_t>(k - q0);
      sx += f[0];
      sy += f[1];
      sz += f[2];
    }
    sa[0] = sx;
    sa[1] = sy;
    sa[2] = sz;
  }
}

}  // namespace

// Rows from which their lengths are as good as random to the branch predictor. Measured
// here (Zen 5): the masked loop is ~8% slower at N = 10^4 and ~8% faster at 10^5.
constexpr int kManyRows = 20000;

void add_listed_pair_forces(const ListedPairs& pairs, int a0, int a1, int limit, int sink,
                            int packed_to, const Vec3Array& position, Vec3Array& out,
                            Packed3& packed_position, Packed3& packed_sum, Packed3& force) {
  const int *first = pairs.first, *pj = pairs.pj;
  // Blocks of agents whose pairs' forces (about 4 pairs per agent at the paper's density,
  // 32 bytes each) stay in L1/L2 between being computed and added. Block by block is pair
  // order: a block's reactions land on later agents, before those add their own pairs.
  // Agents are packed just before a block first reaches them and unpacked as soon as their
  // block is done. (Meant to keep only a window of agents around the block packed; but with
  // agents sorted by cell, the pairs wrapping around the box in z reach the last agents from
  // the first blocks, so nearly everything is packed at once: at 10^5 agents this measured
  // the same as packing everything up front.)
  constexpr int kBlock = 256;
  int packed = std::max(a0, packed_to);  // agents [a0, packed) are packed
  // The agents that pairs wrapping around the box reach from the first blocks: packed first,
  // so that the window does not have to stretch to them.
  const int tail = pairs.wrap_from < pairs.agents ? std::max(packed, pairs.wrap_from)
                                                  : std::numeric_limits<int>::max();
  if (tail < pairs.agents) {
    pack(position, tail, pairs.agents, packed_position);
    pack(out, tail, std::min(pairs.agents, limit), packed_sum);
  }
  const bool many_rows = a1 - a0 >= kManyRows;
  for (int b0 = a0; b0 < a1; b0 += kBlock) {
    const int b1 = std::min(a1, b0 + kBlock);
    int reach = b1;
    for (int q = first[b0]; q < first[b1]; ++q)
      reach = std::max(reach, pj[q] < tail ? pj[q] + 1 : 0);
    reach = std::min(reach, tail);
    if (reach > packed) {
      pack(position, packed, reach, packed_position);
      pack(out, packed, std::min(reach, limit), packed_sum);
      packed = reach;
    }
    force.reserve_slots(first[b1] - first[b0]);
    add_block(first, pairs.pi, pj, b0, b1, limit, sink, pairs.law, packed_position.data(),
              force.data(), packed_sum.data(), many_rows);
    unpack(packed_sum, b0, b1, out);
  }
}

void subtract_reactions(const int* pi, const int* pj, int count, const PairLaw& law,
                        const Packed3& packed_position, Packed3& packed_sum, Packed3& force) {
  force.reserve_slots(count);
  forces_and_reactions(pi, pj, 0, count, std::numeric_limits<int>::max(), 0, law,
                       packed_position.data(), force.data(), packed_sum.data());
}

}  // namespace floc
