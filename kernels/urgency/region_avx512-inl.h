// Per-target fragment of kernels/urgency/region_simd.cc (AVX3 targets only,
// included inside its HWY_NAMESPACE once per target; not a standalone header):
// the one raw AVX-512 instruction of the disk kernels, behind a name.

// vrsqrt14pd: 1/sqrt(x) per lane with relative error < 2^-14 (the seed of
// SqrtNonNeg's Newton steps). Kept as this exact instruction (not
// hn::ApproximateReciprocalSqrt, whose instruction may differ between Highway
// versions and targets) so that the disk sums stay bit-identical.
template <class V>
HWY_INLINE V Rsqrt14Avx512(V x) {
  return V{_mm512_rsqrt14_pd(x.raw)};
}
