// Per-target fragment (included inside a kernel's `spot::HWY_NAMESPACE`, with
// `hn` = hwy::HWY_NAMESPACE, once per target; not a standalone header): a
// broadcast value kept in a struct.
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
