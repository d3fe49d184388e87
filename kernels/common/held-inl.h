// Per-target fragment (included inside a kernel's `spot::HWY_NAMESPACE`, with
// `hn` = hwy::HWY_NAMESPACE, once per target; not a standalone header): what
// replaces vectors kept in structs and arrays, which SVE's sizeless vectors
// cannot be. First, a broadcast value kept in a struct:
//   Held<D>          what the struct stores for one broadcast value of D's lane type;
//   Hold(d, x)       the Held<D> of the scalar x;
//   Use(d, h)        the vector of D with every lane equal to the held value.
// SVE vectors are sizeless and cannot be struct members (nor array elements),
// so on the scalable targets (HWY_HAVE_SCALABLE) Held<D> is the scalar and
// Use() broadcasts it where it is read; elsewhere Held<D> is the vector and
// Use() returns it, so the code of the fixed-width targets is that of a struct
// of vectors. The same values either way.
#if HWY_HAVE_SCALABLE
template <class D>
using Held = hn::TFromD<D>;
template <class D>
HWY_INLINE Held<D> Hold(D, hn::TFromD<D> x) {
  return x;
}
template <class D>
HWY_INLINE hn::Vec<D> Use(D d, Held<D> x) {
  return hn::Set(d, x);
}
#else
template <class D>
using Held = hn::Vec<D>;
template <class D>
HWY_INLINE Held<D> Hold(D d, hn::TFromD<D> x) {
  return hn::Set(d, x);
}
template <class D>
HWY_INLINE hn::Vec<D> Use(D, Held<D> v) {
  return v;
}
#endif

// On the scalable targets only: K vectors (or masks) of D indexed at run
// time, for an algorithm that keeps an array of vectors on the fixed-width
// targets (0 <= k < K):
//   VecArray<T, K> a;   SetAt(d, a, k, v);     GetAt(d, a, k) → the vector last set at k;
//   MaskArray<T, K> m;  SetAt(d, m, k, mask);  GetAt(d, m, k) → the mask last set at k;
// T is the lane type of d.
// An aligned stack buffer of one HWY_MAX_BYTES slot per vector (a mask
// stored as its VecFromMask), read and written by Load/Store.
#if HWY_HAVE_SCALABLE
template <class T, int K>
struct VecArray {
  static constexpr std::size_t kSlot = HWY_MAX_BYTES / sizeof(T);
  HWY_ALIGN T lanes[K * kSlot];
};
template <class T, int K>
struct MaskArray {
  VecArray<T, K> vectors;
};
template <class D, int K>
HWY_INLINE hn::Vec<D> GetAt(D d, const VecArray<hn::TFromD<D>, K>& a, int k) {
  return hn::Load(d, a.lanes + k * a.kSlot);
}
template <class D, int K>
HWY_INLINE void SetAt(D d, VecArray<hn::TFromD<D>, K>& a, int k, hn::Vec<D> v) {
  hn::Store(v, d, a.lanes + k * a.kSlot);
}
template <class D, int K>
HWY_INLINE hn::Mask<D> GetAt(D d, const MaskArray<hn::TFromD<D>, K>& m, int k) {
  return hn::MaskFromVec(GetAt(d, m.vectors, k));
}
template <class D, int K>
HWY_INLINE void SetAt(D d, MaskArray<hn::TFromD<D>, K>& m, int k, hn::Mask<D> mask) {
  SetAt(d, m.vectors, k, hn::VecFromMask(d, mask));
}
#endif  // HWY_HAVE_SCALABLE
