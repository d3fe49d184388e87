// Per-target fragment of kernels/urgency/region_simd.cc (AVX2 and AVX3
// targets only, included inside its HWY_NAMESPACE once per target; not a
// standalone header): the table reads of the disk kernels as one 128-bit load
// per point and in-register transposes instead of hardware gathers (an
// 8-element gather costs several times 8 plain loads on the machines we
// target, more so with the gather data-sampling mitigation). They read the
// same values as the gathers, so the results are bit-identical to them.
// The lambdas carry HWY_ATTR: clang does not give a lambda the target
// attribute of the function around it.

// Pairs (p[i[k]], p[i[k] + 1]) of 2·lanes doubles for k = 0..lanes − 1, as two
// vectors in lane order: s0[k] = p[i[k]], s1[k] = p[i[k] + 1].
template <class V>
HWY_INLINE void LoadPairsX86(const double* HWY_RESTRICT p, const int64_t* HWY_RESTRICT i, V& s0,
                             V& s1) {
  const auto pair = [&](int k) HWY_ATTR { return _mm_loadu_pd(p + i[k]); };
#if HWY_TARGET == HWY_AVX2
  // a holds the pairs of lanes 0, 2 in its two blocks, b those of 1, 3: the
  // unpacks interleave them back into lane order.
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(pair(0)), pair(2), 1);
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(pair(1)), pair(3), 1);
  s0 = V{_mm256_unpacklo_pd(a, b)};
  s1 = V{_mm256_unpackhi_pd(a, b)};
#else
  // Blocks of a: lanes 0, 2, 4, 6; of b: 1, 3, 5, 7.
  __m512d a = _mm512_castpd128_pd512(pair(0));
  __m512d b = _mm512_castpd128_pd512(pair(1));
  a = _mm512_insertf64x2(a, pair(2), 1);
  b = _mm512_insertf64x2(b, pair(3), 1);
  a = _mm512_insertf64x2(a, pair(4), 2);
  b = _mm512_insertf64x2(b, pair(5), 2);
  a = _mm512_insertf64x2(a, pair(6), 3);
  b = _mm512_insertf64x2(b, pair(7), 3);
  s0 = V{_mm512_unpacklo_pd(a, b)};
  s1 = V{_mm512_unpackhi_pd(a, b)};
#endif
}

// Quads q[o[k]] .. q[o[k] + 3] of floats for k = 0..lanes − 1 (the 2×2
// corners (c0, c1, c2, c3) of point k), transposed into lane order: c0[k] =
// q[o[k]], c1[k] = q[o[k] + 1], c2[k] = q[o[k] + 2], c3[k] = q[o[k] + 3].
template <class V>
HWY_INLINE void LoadQuadsX86(const float* HWY_RESTRICT q, const int32_t* HWY_RESTRICT o, V& c0,
                             V& c1, V& c2, V& c3) {
  const auto quad = [&](int k) HWY_ATTR { return _mm_loadu_ps(q + o[k]); };
#if HWY_TARGET == HWY_AVX2
  // Register r holds the quads of points r and r + 4 in its two blocks.
  __m256 reg[4];
  for (int r = 0; r < 4; ++r) {
    reg[r] = _mm256_insertf128_ps(_mm256_castps128_ps256(quad(r)), quad(r + 4), 1);
  }
  const auto unpack_lo_pd = [](__m256 x, __m256 y) HWY_ATTR {
    return _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(x), _mm256_castps_pd(y)));
  };
  const auto unpack_hi_pd = [](__m256 x, __m256 y) HWY_ATTR {
    return _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(x), _mm256_castps_pd(y)));
  };
  const __m256 t0 = _mm256_unpacklo_ps(reg[0], reg[1]), t1 = _mm256_unpackhi_ps(reg[0], reg[1]);
  const __m256 t2 = _mm256_unpacklo_ps(reg[2], reg[3]), t3 = _mm256_unpackhi_ps(reg[2], reg[3]);
#else
  // Register r holds the quads of points r, r + 4, r + 8, r + 12.
  __m512 reg[4];
  for (int r = 0; r < 4; ++r) {
    __m512 x = _mm512_castps128_ps512(quad(r));
    x = _mm512_insertf32x4(x, quad(r + 4), 1);
    x = _mm512_insertf32x4(x, quad(r + 8), 2);
    reg[r] = _mm512_insertf32x4(x, quad(r + 12), 3);
  }
  const auto unpack_lo_pd = [](__m512 x, __m512 y) HWY_ATTR {
    return _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(x), _mm512_castps_pd(y)));
  };
  const auto unpack_hi_pd = [](__m512 x, __m512 y) HWY_ATTR {
    return _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(x), _mm512_castps_pd(y)));
  };
  const __m512 t0 = _mm512_unpacklo_ps(reg[0], reg[1]), t1 = _mm512_unpackhi_ps(reg[0], reg[1]);
  const __m512 t2 = _mm512_unpacklo_ps(reg[2], reg[3]), t3 = _mm512_unpackhi_ps(reg[2], reg[3]);
#endif
  // Per block: t0 = (c0, c0, c1, c1) of points (r0, r1), t2 the same of (r2, r3),
  // t1 and t3 likewise for c2, c3; the 64-bit unpacks finish the transpose.
  c0 = V{unpack_lo_pd(t0, t2)};
  c1 = V{unpack_hi_pd(t0, t2)};
  c2 = V{unpack_lo_pd(t1, t3)};
  c3 = V{unpack_hi_pd(t1, t3)};
}
