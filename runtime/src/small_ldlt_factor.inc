// The body of small_ldlt_factor_n, included twice by modal_system.cpp: for the compile-time sizes
// (FLEXKANE_FACTOR_ATTRIBUTES empty) and for the dynamic size (FLEXKANE_NO_VECTORIZE).
template <int Fixed>
FLEXKANE_FACTOR_ATTRIBUTES bool small_ldlt_factor_n(const double* __restrict M, int n_any, double* __restrict A,
                                                    double* __restrict inv_d) {
  const int n = Fixed > 0 ? Fixed : n_any;
  for (int k = 0; k < n; ++k)
    for (int i = k; i < n; ++i) A[i + n * k] = M[i + n * k];
  for (int j = 0; j < n; ++j) {
    double* Aj = A + n * j;
    if (Aj[j] <= 0) return false;
    const double inv = 1.0 / Aj[j];
    inv_d[j] = inv;
    for (int k = j + 1; k < n; ++k) {
      double* Ak = A + n * k;
      const double l = Aj[k] * inv;
      for (int i = k; i < n; ++i) Ak[i] -= Aj[i] * l;
    }
    for (int i = j + 1; i < n; ++i) Aj[i] *= inv;
  }
  return true;
}
