// The body of ldlt_rcond_bound_n, included twice by modal_system.cpp: once with FLEXKANE_UNROLL
// as `#pragma GCC unroll 40`, for the compile-time sizes (Fixed > 0: their loops unroll completely),
// and once with it empty, for the dynamic size. GCC 12's pragma takes no template-dependent count,
// and loops of unknown length unrolled 40 times took two thirds of modal_system.cpp's compile
// time (docs/results.md, "The main job's build"). FLEXKANE_BOUND_ATTRIBUTES: the rolled one's
// FLEXKANE_NO_VECTORIZE.
// From M = L D L^T (symmetric M, its lower triangle read; no pivoting): M^-1 = L^-T D^-1 L^-1, so
// ||M^-1||_1 <= max_k z_k with C(L) w = e, v = |D|^-1 w, C(L)^T z = v. 0 (and *det = 0) where a
// pivot d is not positive: M is then not positive definite, and the other bounds decide.
template <int Fixed>
FLEXKANE_BOUND_ATTRIBUTES double ldlt_rcond_bound_n(const double* M, int n_any, double* det) {
  const int n = Fixed > 0 ? Fixed : n_any;
  *det = 0;
  if (n > kBoundMax) return 0;
  // The whole M is copied (a fixed-size copy costs less than the triangle's loop); only the lower
  // triangle is read. A pivot that is not a number fails its test; an infinite one leaves the
  // bound 0 through ||M||_1.
  double a[kBoundMax * kBoundMax];  // lower triangle: L(i, k) = a[i + n k], d_k = a[k + n k]
  std::copy(M, M + n * n, a);
  double d = 1;
FLEXKANE_UNROLL
  for (int j = 0; j < n; ++j) {  // right-looking, as small_cholesky_solve
    double* aj = a + n * j;
    if (!(aj[j] > 0)) return 0;
    d *= aj[j];
    const double inv = 1.0 / aj[j];
FLEXKANE_UNROLL
    for (int k = j + 1; k < n; ++k) {
      double* ak = a + n * k;
      const double l = aj[k] * inv;
FLEXKANE_UNROLL
      for (int i = k; i < n; ++i) ak[i] -= aj[i] * l;
    }
FLEXKANE_UNROLL
    for (int i = j + 1; i < n; ++i) aj[i] *= inv;
  }
  *det = d;
  double w[kBoundMax];
FLEXKANE_UNROLL
  for (int i = 0; i < n; ++i) {  // C(L) w = e (unit lower), then v = |D|^-1 w in place
    double s = 1;
FLEXKANE_UNROLL
    for (int k = 0; k < i; ++k) s += std::abs(a[i + n * k]) * w[k];
    w[i] = s;
  }
FLEXKANE_UNROLL
  for (int i = 0; i < n; ++i) w[i] /= a[i + n * i];
  double inverse_norm = 0;
FLEXKANE_UNROLL
  for (int i = n - 1; i >= 0; --i) {  // C(L)^T z = v
    double s = w[i];
FLEXKANE_UNROLL
    for (int k = i + 1; k < n; ++k) s += std::abs(a[k + n * i]) * w[k];
    w[i] = s;
    inverse_norm = std::max(inverse_norm, s);
  }
  return finite_or_zero(1.0 / (one_norm(M, n) * inverse_norm));
}

