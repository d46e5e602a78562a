#pragma once
// The x86 vector lane types of the kernels (kernels_impl.h): four doubles with AVX2, eight
// with AVX-512. Included only by the translation unit compiled for that target
// (kernels_avx2.cpp, kernels_avx512.cpp), which names the Tag that makes its types its own.
//
// Besides the arithmetic of lanes.h, the kernels move agents packed as records (x, y, z, 0),
// four doubles each (pair_kernel.h), to and from lanes:
//   gather_differences  lanes of rec[i[l]] - rec[j[l]] (one 256-bit load per agent)
//   store_records       kWidth lanes of x, y, z -> kWidth records
//   load_records        kWidth records -> lanes of x, y, z
//   Rec, rec_*          one record (one agent's sum)
// and, with AVX-512, the pair forces computed on the records themselves (kRecordForces),
// which saves the transposes back: difference_records (eight pairs' rec[i] - rec[j], two
// records to a vector), record_norms (their |r|^2 in lanes, each lane norm2's
// (x^2 + y^2) + z^2) and store_scaled_records (each record times its lane's factor, w kept
// 0, stored in pair order);
// and the neighbour list's candidates: mask_bits, greater_bits, compress_ids, copy_*.

#include <immintrin.h>

#include <cstdint>

namespace floc {

#if defined(__AVX2__)
template <class Tag>
struct BasicAvx2Lanes {
  using V = __m256d;
  using M = __m256d;
  using Rec = __m256d;
  static constexpr int kWidth = 4;
  static constexpr bool kMaskedRows = false;
  static V set(double x) { return _mm256_set1_pd(x); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V sqrt(V a) { return _mm256_sqrt_pd(a); }
  static M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static V select(M m, V a, V b) { return _mm256_blendv_pd(b, a, m); }
  static V loadu(const double* p) { return _mm256_loadu_pd(p); }
  static void storeu(double* p, V v) { _mm256_storeu_pd(p, v); }

  // Four records (x y z w) in r[0..3] -> x, y, z of the four.
  static void to_lanes(const __m256d r[4], V& x, V& y, V& z) {
    const __m256d xz01 = _mm256_unpacklo_pd(r[0], r[1]), yw01 = _mm256_unpackhi_pd(r[0], r[1]);
    const __m256d xz23 = _mm256_unpacklo_pd(r[2], r[3]), yw23 = _mm256_unpackhi_pd(r[2], r[3]);
    x = _mm256_permute2f128_pd(xz01, xz23, 0x20);
    y = _mm256_permute2f128_pd(yw01, yw23, 0x20);
    z = _mm256_permute2f128_pd(xz01, xz23, 0x31);
  }
  static void gather_differences(const double* rec, const int* i, const int* j, V& dx, V& dy,
                                 V& dz) {
    __m256d d[4];
    for (int l = 0; l < 4; ++l)
      d[l] = _mm256_sub_pd(_mm256_loadu_pd(rec + 4 * static_cast<std::ptrdiff_t>(i[l])),
                           _mm256_loadu_pd(rec + 4 * static_cast<std::ptrdiff_t>(j[l])));
    to_lanes(d, dx, dy, dz);
  }
  static void store_records(V x, V y, V z, double* out) {
    const __m256d zero = _mm256_setzero_pd();
    const __m256d xy02 = _mm256_unpacklo_pd(x, y), xy13 = _mm256_unpackhi_pd(x, y);
    const __m256d z02 = _mm256_unpacklo_pd(z, zero), z13 = _mm256_unpackhi_pd(z, zero);
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(xy02, z02, 0x20));
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(xy13, z13, 0x20));
    _mm256_storeu_pd(out + 8, _mm256_permute2f128_pd(xy02, z02, 0x31));
    _mm256_storeu_pd(out + 12, _mm256_permute2f128_pd(xy13, z13, 0x31));
  }
  static void load_records(const double* in, V& x, V& y, V& z) {
    const __m256d r[4] = {_mm256_loadu_pd(in), _mm256_loadu_pd(in + 4), _mm256_loadu_pd(in + 8),
                          _mm256_loadu_pd(in + 12)};
    to_lanes(r, x, y, z);
  }
  // The x, y, z lanes and back measured faster here than forces on the records (0.96x).
  static constexpr bool kRecordForces = false;
  static Rec rec_load(const double* p) { return _mm256_loadu_pd(p); }
  static void rec_store(double* p, Rec r) { _mm256_storeu_pd(p, r); }
  static Rec rec_add(Rec a, Rec b) { return _mm256_add_pd(a, b); }
  static Rec rec_sub(Rec a, Rec b) { return _mm256_sub_pd(a, b); }

  static unsigned mask_bits(M m) { return static_cast<unsigned>(_mm256_movemask_pd(m)); }
  static unsigned greater_bits(const int* ids, int i) {
    const __m128i id = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids));
    return static_cast<unsigned>(
        _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(id, _mm_set1_epi32(i)))));
  }
  // The kept ids, in order, at out[0 ..) (four entries written): a byte shuffle per mask.
  static int compress_ids(unsigned keep, const int* ids, int* out) {
    struct Table {
      alignas(16) std::uint8_t shuffle[16][16];
      constexpr Table() : shuffle() {
        for (unsigned m = 0; m < 16; ++m) {
          unsigned k = 0;
          for (unsigned l = 0; l < 4; ++l)
            if (m & (1u << l))
              for (unsigned b = 0; b < 4; ++b, ++k)
                shuffle[m][k] = static_cast<std::uint8_t>(4 * l + b);
          for (; k < 16; ++k) shuffle[m][k] = 0x80;
        }
      }
    };
    static constexpr Table kTable;
    const __m128i id = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids));
    const __m128i order = _mm_load_si128(reinterpret_cast<const __m128i*>(kTable.shuffle[keep]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_shuffle_epi8(id, order));
    return __builtin_popcount(keep);
  }
  static void copy_doubles(const double* from, double* to) {
    _mm256_storeu_pd(to, _mm256_loadu_pd(from));
  }
  static void copy_ids(const int* from, int* to) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(from)));
  }
  static void count_ids(int k, int* to) {  // k, k + 1, ...
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to),
                     _mm_add_epi32(_mm_set1_epi32(k), _mm_setr_epi32(0, 1, 2, 3)));
  }
};
#endif

#if defined(__AVX512F__) && defined(__AVX512VL__)
template <class Tag>
struct BasicAvx512Lanes {
  using V = __m512d;
  using M = __mmask8;
  using Rec = __m256d;
  static constexpr int kWidth = 8;
  static constexpr bool kMaskedRows = true;
  static V set(double x) { return _mm512_set1_pd(x); }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static V select(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
  static V loadu(const double* p) { return _mm512_loadu_pd(p); }
  static void storeu(double* p, V v) { _mm512_storeu_pd(p, v); }

  // Eight records <-> x, y, z: r[l] holds records l and l + 4 side by side (l = 0..3).
  static __m512i lo() { return _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13); }
  static __m512i hi() { return _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15); }
  static void to_lanes(const __m512d r[4], V& x, V& y, V& z) {
    const __m512d xz01 = _mm512_unpacklo_pd(r[0], r[1]), y01 = _mm512_unpackhi_pd(r[0], r[1]);
    const __m512d xz23 = _mm512_unpacklo_pd(r[2], r[3]), y23 = _mm512_unpackhi_pd(r[2], r[3]);
    x = _mm512_permutex2var_pd(xz01, lo(), xz23);
    y = _mm512_permutex2var_pd(y01, lo(), y23);
    z = _mm512_permutex2var_pd(xz01, hi(), xz23);
  }
  static __m512d pair(__m256d a, __m256d b) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(a), b, 1);
  }
  static void gather_differences(const double* rec, const int* i, const int* j, V& dx, V& dy,
                                 V& dz) {
    auto at = [rec](int k) { return _mm256_loadu_pd(rec + 4 * static_cast<std::ptrdiff_t>(k)); };
    __m512d d[4];
    for (int l = 0; l < 4; ++l)
      d[l] = pair(_mm256_sub_pd(at(i[l]), at(j[l])), _mm256_sub_pd(at(i[l + 4]), at(j[l + 4])));
    to_lanes(d, dx, dy, dz);
  }
  static void store_records(V x, V y, V z, double* out) {
    const __m512d zero = _mm512_setzero_pd();
    const __m512d xy_even = _mm512_unpacklo_pd(x, y), xy_odd = _mm512_unpackhi_pd(x, y);
    const __m512d z_even = _mm512_unpacklo_pd(z, zero), z_odd = _mm512_unpackhi_pd(z, zero);
    const __m512d g04 = _mm512_permutex2var_pd(xy_even, lo(), z_even);
    const __m512d g26 = _mm512_permutex2var_pd(xy_even, hi(), z_even);
    const __m512d g15 = _mm512_permutex2var_pd(xy_odd, lo(), z_odd);
    const __m512d g37 = _mm512_permutex2var_pd(xy_odd, hi(), z_odd);
    _mm256_storeu_pd(out, _mm512_castpd512_pd256(g04));
    _mm256_storeu_pd(out + 4, _mm512_castpd512_pd256(g15));
    _mm256_storeu_pd(out + 8, _mm512_castpd512_pd256(g26));
    _mm256_storeu_pd(out + 12, _mm512_castpd512_pd256(g37));
    _mm256_storeu_pd(out + 16, _mm512_extractf64x4_pd(g04, 1));
    _mm256_storeu_pd(out + 20, _mm512_extractf64x4_pd(g15, 1));
    _mm256_storeu_pd(out + 24, _mm512_extractf64x4_pd(g26, 1));
    _mm256_storeu_pd(out + 28, _mm512_extractf64x4_pd(g37, 1));
  }
  static void load_records(const double* in, V& x, V& y, V& z) {
    __m512d r[4];
    for (int l = 0; l < 4; ++l)
      r[l] = pair(_mm256_loadu_pd(in + 4 * l), _mm256_loadu_pd(in + 4 * (l + 4)));
    to_lanes(r, x, y, z);
  }
  // Pairs 2m and 2m + 1 side by side in d[m]; their norms in lanes m and m + 4.
  static constexpr bool kRecordForces = true;
  static void difference_records(const double* rec, const int* i, const int* j, V d[4]) {
    auto at = [rec](int k) { return _mm256_loadu_pd(rec + 4 * static_cast<std::ptrdiff_t>(k)); };
    for (int m = 0; m < 4; ++m)
      d[m] = pair(_mm256_sub_pd(at(i[2 * m]), at(j[2 * m])),
                  _mm256_sub_pd(at(i[2 * m + 1]), at(j[2 * m + 1])));
  }
  static V record_norms(const V d[4]) {
    // (x^2 + y^2, z^2 + 0) of pairs (0, 2 | 1, 3) and (4, 6 | 5, 7); w = 0 makes z^2 + w^2 =
    // z^2 exactly.
    const __m512d q0 = _mm512_mul_pd(d[0], d[0]), q1 = _mm512_mul_pd(d[1], d[1]);
    const __m512d q2 = _mm512_mul_pd(d[2], d[2]), q3 = _mm512_mul_pd(d[3], d[3]);
    const __m512d s01 = _mm512_add_pd(_mm512_unpacklo_pd(q0, q1), _mm512_unpackhi_pd(q0, q1));
    const __m512d s23 = _mm512_add_pd(_mm512_unpacklo_pd(q2, q3), _mm512_unpackhi_pd(q2, q3));
    return _mm512_add_pd(_mm512_permutex2var_pd(s01, lo(), s23),
                         _mm512_permutex2var_pd(s01, hi(), s23));
  }
  static void store_scaled_records(const V d[4], V f, double* out) {
    for (int m = 0; m < 4; ++m) {
      const __m512i lanes = _mm512_setr_epi64(m, m, m, m, m + 4, m + 4, m + 4, m + 4);
      _mm512_storeu_pd(out + 8 * m,
                       _mm512_maskz_mul_pd(0x77, d[m], _mm512_permutexvar_pd(lanes, f)));
    }
  }
  static Rec rec_load(const double* p) { return _mm256_loadu_pd(p); }
  static void rec_store(double* p, Rec r) { _mm256_storeu_pd(p, r); }
  static Rec rec_add(Rec a, Rec b) { return _mm256_add_pd(a, b); }
  static Rec rec_sub(Rec a, Rec b) { return _mm256_sub_pd(a, b); }

  // Eight rows at once, their k-th terms added together (masked where a row is shorter):
  // sum[l] += g[row[l] + k] for k < len[l], in k order: each row's own order.
  static void add_rows_masked(double* const sum_at[8], const double* const row[8],
                              const int len[8]) {
    __m256d sum[8];
    int longest = 0;
    for (int l = 0; l < 8; ++l) {
      sum[l] = _mm256_loadu_pd(sum_at[l]);
      longest = len[l] > longest ? len[l] : longest;
    }
    for (int k = 0; k < longest; ++k)
      for (int l = 0; l < 8; ++l) {
        const __mmask8 live = k < len[l] ? 0xf : 0;
        sum[l] =
            _mm256_mask_add_pd(sum[l], live, sum[l], _mm256_maskz_loadu_pd(live, row[l] + 4 * k));
      }
    for (int l = 0; l < 8; ++l) _mm256_storeu_pd(sum_at[l], sum[l]);
  }

  static unsigned mask_bits(M m) { return m; }
  static unsigned greater_bits(const int* ids, int i) {
    const __m256i id = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ids));
    return _mm256_cmpgt_epi32_mask(id, _mm256_set1_epi32(i));
  }
  static int compress_ids(unsigned keep, const int* ids, int* out) {
    const __m256i id = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ids));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out),
                        _mm256_maskz_compress_epi32(static_cast<__mmask8>(keep), id));
    return __builtin_popcount(keep);
  }
  static void copy_doubles(const double* from, double* to) {
    _mm512_storeu_pd(to, _mm512_loadu_pd(from));
  }
  static void copy_ids(const int* from, int* to) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(to),
                        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(from)));
  }
  static void count_ids(int k, int* to) {
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(to),
        _mm256_add_epi32(_mm256_set1_epi32(k), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  }
};
#endif

}  // namespace floc
