#include "flexkane/modal_system.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flexkane/errors.hpp"
#include "flexkane/kernels.hpp"
#include "flexkane/modal_integrals.hpp"

namespace flexkane {

// ---------------------------------------------------------------- loads

const char* kernel_load_slot(const Load& l) {
  // Indexed by Direction: n1, n2, a1, a2.
  static const char* const force[] = {slot::force_n1, slot::force_n2, slot::force_a1, slot::force_a2};
  static const char* const hub[] = {slot::hub_force_n1, slot::hub_force_n2, slot::hub_force_a1, slot::hub_force_a2};
  static const char* const span[] = {slot::span_n1, slot::span_n2, slot::span_a1, slot::span_a2};
  static_assert(static_cast<int>(Direction::n1) == 0 && static_cast<int>(Direction::a2) == 3);
  const int d = static_cast<int>(l.direction);
  switch (l.kind) {
    case Load::Kind::torque: return l.on_hub ? slot::hub_torque : slot::torque;
    case Load::Kind::force: return l.on_hub ? hub[d] : force[d];
    case Load::Kind::distributed: return span[d];
  }
  return slot::torque;
}

KernelLoads::KernelLoads(const fk_model_info& info, const Scene& scene) : n_slots_(info.n_loads) {
  auto slot_of = [&](const char* name) {
    for (int i = 0; i < info.n_loads; ++i)
      if (std::strcmp(info.load_names[i], name) == 0) return i;
    return -1;
  };
  bool have_torque = false, have_force = false, have_span = false;
  // Chains of scaled histories resolved to their sources once (the error names the load).
  const std::vector<ResolvedHistory> all = resolve_loads(scene);
  for (std::size_t k = 0; k < scene.loads.size(); ++k) {
    const Load& l = scene.loads[k];
    const ResolvedHistory& resolved = all[k];
    const TimeHistory* h = resolved.history;
    const double factor = resolved.factor;
    const char* slot_name = kernel_load_slot(l);
    if (l.kind == Load::Kind::distributed) {
      // Per unit length over its span: one span per kernel set (its ends are properties).
      if (have_span && (l.from != dD0_ || l.to != dD1_))
        throw ModelError("distributed loads on two spans ([" + std::to_string(dD0_) + ", " + std::to_string(dD1_) +
                         "] m and [" + std::to_string(l.from) + ", " + std::to_string(l.to) +
                         "] m): a kernel carries one span");
      have_span = true;
      dD0_ = l.from;
      dD1_ = l.to;
    } else if (l.on_hub) {
      // On the hub: its own slots, any number of loads.
    } else if (l.kind == Load::Kind::torque) {
      if (have_torque && l.location != dT_)
        throw ModelError("torques at two points (" + std::to_string(dT_) + " m and " +
                         std::to_string(l.location) + " m): a kernel carries one torque point");
      have_torque = true;
      dT_ = l.location;
    } else {
      if (have_force && l.location != dR_)
        throw ModelError("forces at two points (" + std::to_string(dR_) + " m and " +
                         std::to_string(l.location) + " m): a kernel carries one force point");
      have_force = true;
      dR_ = l.location;
    }
    const int slot = slot_of(slot_name);
    if (slot < 0)
      throw ModelError("load '" + l.name + "' needs the kernel term " + slot_name + ", which model " +
                       info.model + " does not carry");
    terms_.push_back({slot, h, factor});
  }
}

void KernelLoads::evaluate(double t, double* loads) const {
  for (int i = 0; i < n_slots_; ++i) loads[i] = 0;
  for (const Term& term : terms_) loads[term.slot] += term.factor * history_value(*term.history, t);
}

// ---------------------------------------------------------------- system

namespace {
// From this length on, the structured solve's products are Eigen's packed ones: below it, their
// dynamic-size set-up costs more than the pairs save (measured, docs/kernel_bench.md).
constexpr int kPackedSize = 8;

// Below kPackedSize the blocks' sizes are compile-time constants (a switch on the size), so that
// the compiler unrolls their loops completely: the shipped sets' blocks are 3 to 7 long, where the
// loop overhead of a dynamic size cost more than the multiply-adds.
template <int Size>
inline void four_dots_fixed(const double* row, const double* x, int stride, double* out) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (int i = 0; i < Size; ++i) {
    s0 += row[i] * x[i];
    s1 += row[i] * x[stride + i];
    s2 += row[i] * x[2 * stride + i];
    s3 += row[i] * x[3 * stride + i];
  }
  out[0] = s0, out[1] = s1, out[2] = s2, out[3] = s3;
}

// udot[to[i]] = sum_j B[i * Size + j] g[j]: one block of M0^-1 (row-major) times g.
template <int Size>
inline void block_product_fixed(const double* B, const double* g, const int* to, double* udot) {
  for (int i = 0; i < Size; ++i, B += Size) {
    double sum = 0;
    for (int j = 0; j < Size; ++j) sum += B[j] * g[j];
    udot[to[i]] = sum;
  }
}

// The cases 1 .. kPackedSize - 1 of a switch on a size: function<size>(args...), then return.
#define FLEXKANE_FIXED_SIZE_CASES(function, ...) \
  case 1:                                         \
    function<1>(__VA_ARGS__);                     \
    return;                                       \
  case 2:                                         \
    function<2>(__VA_ARGS__);                     \
    return;                                       \
  case 3:                                         \
    function<3>(__VA_ARGS__);                     \
    return;                                       \
  case 4:                                         \
    function<4>(__VA_ARGS__);                     \
    return;                                       \
  case 5:                                         \
    function<5>(__VA_ARGS__);                     \
    return;                                       \
  case 6:                                         \
    function<6>(__VA_ARGS__);                     \
    return;                                       \
  case 7:                                         \
    function<7>(__VA_ARGS__);                     \
    return;
static_assert(kPackedSize == 8, "FLEXKANE_FIXED_SIZE_CASES covers the sizes below kPackedSize");

// out[k] = row . x_k for the four vectors x_k = x + k * stride, each of length size.
inline void four_dots(const double* row, const double* x, int stride, int size, double* out) {
  if (size >= kPackedSize) {
    using Vec = Eigen::Map<const Eigen::VectorXd>;
    const Vec r(row, size);
    for (int k = 0; k < 4; ++k) out[k] = r.dot(Vec(x + k * stride, size));
    return;
  }
  switch (size) { FLEXKANE_FIXED_SIZE_CASES(four_dots_fixed, row, x, stride, out) }
}

// udot[to[i]] = (B g)_i for a block's size x size inverse B (row-major), size < kPackedSize.
inline void small_block_product(const double* B, const double* g, const int* to, int size, double* udot) {
  switch (size) { FLEXKANE_FIXED_SIZE_CASES(block_product_fixed, B, g, to, udot) }
}
#undef FLEXKANE_FIXED_SIZE_CASES

// The solve of a small symmetric positive definite M x = b (M column-major, its lower triangle
// read) by M = L D L^T in a stack buffer, right-looking: each column's update of the columns after
// it is independent work (no chain of dependent sums, which bounds the left-looking form and
// Eigen's unblocked LLT at these sizes), and a column's only serial step is one division (no
// square root). For n up to kSmallCholesky; larger n use Eigen's LLT. Returns false where a pivot
// is <= 0 (M not positive definite; a NaN goes on, as in Eigen's, to the finiteness check).
constexpr int kSmallCholesky = 24;
// The factorization's body (small_ldlt_factor.inc) twice: for the compile-time sizes, and for the
// dynamic size (13, 15 and 19 coordinates among the sweep's sets) without the vectorizer: at
// these loop lengths (1 to n - 1) the vector loops' set-up and remainders cost more than they save
// (docs/kernel_bench.md "The small factorizations' loops"). The elementwise updates are the same
// operations either way: the same numbers.
#if defined(__GNUC__) && !defined(__clang__)
#define FLEXKANE_NO_VECTORIZE __attribute__((optimize("no-tree-vectorize")))
#else
#define FLEXKANE_NO_VECTORIZE
#endif
namespace fixed_size {
#define FLEXKANE_FACTOR_ATTRIBUTES
#include "small_ldlt_factor.inc"
#undef FLEXKANE_FACTOR_ATTRIBUTES
}  // namespace fixed_size
namespace dynamic_size {
#define FLEXKANE_FACTOR_ATTRIBUTES FLEXKANE_NO_VECTORIZE
#include "small_ldlt_factor.inc"
#undef FLEXKANE_FACTOR_ATTRIBUTES
}  // namespace dynamic_size

// Fixed > 0: n is that compile-time constant (the shipped sets' sizes, small_ldlt's dispatch), so
// that the loops unroll; the same operations in the same order as the dynamic size, so the same
// numbers. The factorization alone, into A (n x n, column-major, L below the diagonal) and inv_d;
// false where a pivot is <= 0.
template <int Fixed>
bool small_ldlt_factor_n(const double* __restrict M, int n_any, double* __restrict A, double* __restrict inv_d) {
  if constexpr (Fixed > 0)
    return fixed_size::small_ldlt_factor_n<Fixed>(M, n_any, A, inv_d);
  else
    return dynamic_size::small_ldlt_factor_n<0>(M, n_any, A, inv_d);
}

// x = M^-1 x in place from small_ldlt_factor_n's A and inv_d: the sweeps of small_cholesky_solve,
// in its order.
template <int Fixed>
void small_ldlt_solve_n(const double* __restrict A, const double* __restrict inv_d, int n_any, double* __restrict x) {
  const int n = Fixed > 0 ? Fixed : n_any;
  for (int j = 0; j < n; ++j) {  // L y = b, column by column
    const double* Aj = A + n * j;
    const double xj = x[j];
    for (int i = j + 1; i < n; ++i) x[i] -= Aj[i] * xj;
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = D^-1 y
    const double* Ai = A + n * i;
    double sum = x[i] * inv_d[i];
    for (int k = i + 1; k < n; ++k) sum -= Ai[k] * x[k];
    x[i] = sum;
  }
}

// g = f - M udot (M column-major, [M | f] as mass_forcing writes it), column by column.
template <int Fixed>
void mass_residual_n(const double* __restrict Mf, int n_any, const double* __restrict udot, double* __restrict g) {
  const int n = Fixed > 0 ? Fixed : n_any;
  const double* f = Mf + n * n;
  for (int i = 0; i < n; ++i) g[i] = f[i];
  for (int k = 0; k < n; ++k) {
    const double* col = Mf + n * k;
    const double a = udot[k];
    for (int i = 0; i < n; ++i) g[i] -= col[i] * a;
  }
}

// The three above in one, for n <= kSmallCholesky: g = f - M udot, then (with A, inv_d of M when
// factor; false where it fails) g = M_c^-1 g.
template <int Fixed>
bool small_mass_residual_n(const double* Mf, int n, const double* udot, bool factor, double* A, double* inv_d,
                           double* g) {
  if (factor && !small_ldlt_factor_n<Fixed>(Mf, n, A, inv_d)) return false;
  mass_residual_n<Fixed>(Mf, n, udot, g);
  small_ldlt_solve_n<Fixed>(A, inv_d, n, g);
  return true;
}

// The field sets 0x1, 1x2, 2x3, 2x5 and 3x5 (n = 4, 6, 8, 10, 11) at compile time.
bool small_mass_residual(const double* Mf, int n, const double* udot, bool factor, double* A, double* inv_d,
                         double* g) {
  switch (n) {
    case 4: return small_mass_residual_n<4>(Mf, n, udot, factor, A, inv_d, g);
    case 6: return small_mass_residual_n<6>(Mf, n, udot, factor, A, inv_d, g);
    case 8: return small_mass_residual_n<8>(Mf, n, udot, factor, A, inv_d, g);
    case 10: return small_mass_residual_n<10>(Mf, n, udot, factor, A, inv_d, g);
    case 11: return small_mass_residual_n<11>(Mf, n, udot, factor, A, inv_d, g);
    default: return small_mass_residual_n<0>(Mf, n, udot, factor, A, inv_d, g);
  }
}

// x = M^-1 b: small_ldlt_factor_n, then small_ldlt_solve_n (the same operations, in the same order, as
// one pass with the forward sweep inside the factorization: the same numbers).
template <int Fixed>
bool small_cholesky_solve_n(const double* __restrict M, int n_any, const double* __restrict b, double* __restrict x) {
  const int n = Fixed > 0 ? Fixed : n_any;
  double A[kSmallCholesky * kSmallCholesky];  // column-major, lower triangle: L(i, k) = A[i + n k]
  double inv_d[kSmallCholesky];
  if (!small_ldlt_factor_n<Fixed>(M, n, A, inv_d)) return false;
  for (int i = 0; i < n; ++i) x[i] = b[i];
  small_ldlt_solve_n<Fixed>(A, inv_d, n, x);
  return true;
}

// The field sets' sizes at compile time, as small_mass_residual.
bool small_cholesky_solve(const double* M, int n, const double* b, double* x) {
  switch (n) {
    case 4: return small_cholesky_solve_n<4>(M, n, b, x);
    case 6: return small_cholesky_solve_n<6>(M, n, b, x);
    case 8: return small_cholesky_solve_n<8>(M, n, b, x);
    case 10: return small_cholesky_solve_n<10>(M, n, b, x);
    case 11: return small_cholesky_solve_n<11>(M, n, b, x);
    default: return small_cholesky_solve_n<0>(M, n, b, x);
  }
}

}  // namespace

void ModalSystem::set_modal_dashpots(const std::vector<double>& ratios, const Eigen::MatrixXd& M0,
                                     const ModeFamily& modes, ParameterInputs in) {
  // Computed here, not emitted: the ratios are scene values, and M0_kk (with a tip body's or
  // hub's share) and K_kk belong to the beam and mode family of the run, so one kernel set (c2_k
  // as properties) serves every set of ratios. For the clamped beam's orthogonal modes the
  // bending block is diagonal and mode k decays with exactly zeta_k (docs/damping.md).
  // The scene's check covers its own bending count; a model chosen otherwise (--modes auto, a
  // --kernel set) meets the same rule here.
  if (static_cast<int>(ratios.size()) < info_.n_bending)
    throw ModelError("damping.ratios: " + std::to_string(ratios.size()) + " ratios for the " +
                     std::to_string(info_.n_bending) + " bending modes of model " + info_.model +
                     "; expected one per bending mode");
  c2_.assign(static_cast<std::size_t>(info_.n_bending), 0.0);
  for (int k = 1; k <= info_.n_bending; ++k) {
    const int r = info_.n_stretch + k - 1;
    c2_[k - 1] = 2 * ratios[k - 1] * std::sqrt(bending_stiffness(modes, in, k) * M0(r, r));
  }
  in.c2 = c2_;
  const std::vector<double> p = parameter_values(info_, modes, in);
  check_kernel_status(info_, FK_KERNEL_constants, info_.constants(p.data(), c_.data()));
}

namespace {
// The mass solve asked for (automatic: the model's best), checked against what the model allows.
MassSolve checked_mass_solve(const fk_model_info& info, MassSolve solve) {
  if (solve == MassSolve::automatic)
    solve = info.mass_symmetric
                ? MassSolve::cholesky
                : (info.mass_elastic_columns_constant ? MassSolve::structured : MassSolve::lu);
  if (solve == MassSolve::structured && !info.mass_elastic_columns_constant)
    throw ModelError(std::string("integrator.mass_solve (--mass-solve) = structured: the structured mass solve needs "
                                 "constant elastic columns; model ") +
                     info.model + " has not (expected auto, lu or cholesky)");
  if (solve == MassSolve::cholesky && !info.mass_symmetric)
    throw ModelError(std::string("integrator.mass_solve (--mass-solve) = cholesky: a Cholesky mass solve needs a "
                                 "symmetric mass matrix; model ") +
                     info.model + " has not (expected auto, lu or structured)");
  return solve;
}

// The scene's values of the model's parameters, each part of the scene checked against a model
// that carries it (ModelError naming what is missing).
ParameterInputs scene_parameter_inputs(const fk_model_info& info, const Scene& scene,
                                       const KernelLoads& loads) {
  ParameterInputs in{scene.beam.rho, scene.beam.EA,           scene.beam.EI,
                     scene.beam.L,   loads.torque_location(), loads.force_location()};
  in.m_tip = scene.tip.mass;
  in.J_tip = scene.tip.inertia;
  in.e_tip = scene.tip.offset;
  in.m_hub = scene.hub.mass;
  in.J_hub = scene.hub.inertia;
  in.r_hub = scene.hub.radius;
  in.gx = scene.gravity.gx;
  in.gy = scene.gravity.gy;
  in.dD0 = loads.span_from();
  in.dD1 = loads.span_to();
  in.eta_KV = scene.damping.eta_EI;
  if (scene.damping.any() && !has_parameter(info, "eta_KV"))
    throw ModelError(std::string("the scene's damping needs a model that carries it; model ") + info.model +
                     " does not");
  in.beam = &scene.beam;  // a tapered set's rho(x), EA(x), EI(x) (issue 27)
  if (scene.gravity.present && !has_parameter(info, slot::gravity_x))
    throw ModelError(std::string("the scene's gravity needs a model that carries it; model ") + info.model + " does not");
  if (scene.tip.present && !has_parameter(info, "m_tip"))
    throw ModelError(std::string("the scene's tip body needs a model with one; model ") + info.model + " has none");
  if (scene.hub.present && !has_parameter(info, "m_hub"))
    throw ModelError(std::string("the scene's hub needs a model with one; model ") + info.model + " has none");
  if (scene.beam.tapered() && !carries_taper(info))
    throw ModelError(std::string("the scene's tapered beam needs a model that carries one (--taper); model ") +
                     info.model + " does not");
  return in;
}

// The mass matrix at rest M0, with its LU lu0, checked: finite, not singular, its determinant in
// double range. Returns det M0.
double checked_mass_at_rest(const fk_model_info& info, const Eigen::MatrixXd& M0,
                            const Eigen::PartialPivLU<Eigen::MatrixXd>& lu0, double rcond_floor) {
  if (!M0.allFinite())
    throw ModelError(std::string("the mass matrix of ") + info.model +
                     " at rest has entries out of double range for this beam (rho, L)");
  const double det0 = lu0.determinant(), rcond0 = lu0.rcond();
  if (!(rcond0 >= rcond_floor) || rcond0 == 0) {
    std::ostringstream o;
    o << "the mass matrix of " << info.model << " is singular at rest for this beam (rcond " << rcond0;
    if (rcond0 > 0) o << ", below integrator.rcond_floor = " << rcond_floor;
    o << ")";
    throw ModelError(o.str());
  }
  // A well-conditioned M0 whose determinant leaves double range (a heavy or long beam): not
  // singular, but det M / det M0, the health figure, cannot be formed.
  if (!std::isfinite(det0) || det0 == 0 || !std::isfinite(1 / det0))
    throw ModelError(std::string("the mass matrix of ") + info.model +
                     " at rest is well conditioned (rcond " + std::to_string(rcond0) +
                     ") but its determinant is out of double range (" +
                     (std::isfinite(det0) && std::abs(det0) < 1 ? "underflows" : "overflows") +
                     "): the beam's rho and L are too large or too small in SI units");
  return det0;
}
}  // namespace

ModalSystem::ModalSystem(const fk_model_info& info, const Scene& scene, MassSolve solve)
    : info_(info),
      n_(info.n),
      solve_(solve),
      family_(make_mode_family(scene, info.n_bending)),
      loads_(info, scene) {
  const ModeFamily& modes = *family_;
  // A field model reads the family at its kernel's fixed nodes: a family whose derivatives jump
  // inside the span would be integrated across the jump (validate_scene refuses it for the scene's
  // own method; this is for a model chosen otherwise: --method auto, a --kernel set).
  const bool node_values = std::any_of(info.params, info.params + info.n_params,
                                       [](const fk_param_info& p) { return p.kind == FK_PARAM_NODE_VALUE; });
  if (node_values && !modes.breaks(scene.beam.L).empty())
    throw ModelError("model.mode_family = static-correction: model " + std::string(info.model) +
                     " evaluates the modes at fixed quadrature nodes, and a load inside the span kinks its static "
                     "shape; expected the loads at the free end, method present, present-sym or classical, or "
                     "mode_family = \"cantilever\"");
  solve_ = checked_mass_solve(info, solve_);
  rcond_floor_ = scene.integrator.rcond_floor;
  const ParameterInputs in = scene_parameter_inputs(info, scene, loads_);
  const std::vector<double> p = parameter_values(info, modes, in);
  c_.assign(static_cast<std::size_t>(std::max(1, info.n_constants)), 0.0);
  check_kernel_status(info, FK_KERNEL_constants, info.constants(p.data(), c_.data()));

  const int n = n_;
  M_ = Eigen::MatrixXd::Zero(n, n);
  if (info.mass_outputs) mass_outputs_.assign(static_cast<std::size_t>(n * n + FK_N_OUTPUTS), 0.0);
  for (Eigen::VectorXd* v : {&rcond_work_.v, &rcond_work_.sign, &rcond_work_.old_sign, &rcond_work_.t})
    *v = Eigen::VectorXd::Zero(n);
  Mf_ = Eigen::MatrixXd::Zero(n, n + 1);
  loads_buf_ = Eigen::VectorXd::Zero(std::max(1, info.n_loads));
  J_ = Eigen::MatrixXd::Zero(n, 2 * n);
  Jk_ = Eigen::MatrixXd::Zero(n, 2 * n);
  JDM_ = Eigen::MatrixXd::Zero(n, 4 * n);
  dfdu_ = Eigen::MatrixXd::Zero(n, 2 * n);
  work_dy_.assign(static_cast<std::size_t>(2 * n), 0.0);
  work_fp_ = work_dy_;
  work_fm_ = work_dy_;

  const std::vector<double> q0(static_cast<std::size_t>(n), 0.0);
  Eigen::MatrixXd M0 = Eigen::MatrixXd::Zero(n, n), C0 = Eigen::MatrixXd::Zero(n, 3);
  check_kernel_status(info, FK_KERNEL_mass, info.mass(q0.data(), c_.data(), M0.data()));
  check_kernel_status(info, FK_KERNEL_mass_rigid_columns,
                      info.mass_rigid_columns(q0.data(), c_.data(), C0.data()));
  Eigen::PartialPivLU<Eigen::MatrixXd> lu0(M0);
  const double det0 = checked_mass_at_rest(info, M0, lu0, rcond_floor_);
  det0_sign_ = det0 > 0 ? 1 : -1;
  if (!scene.damping.ratios.empty()) set_modal_dashpots(scene.damping.ratios, M0, modes, in);
  const Eigen::MatrixXd M0inv = lu0.inverse();
  det_M0inv_ = M0inv.determinant();  // det M/det M0 = det M * this (mass_health)
  if (solve_ == MassSolve::structured) {
    factor_mass_blocks(M0, C0);
    // The structured rcond bound's constants (check_conditioning, RcondBounds::structured).
    m0inv_norm_ = M0inv.cwiseAbs().colwise().sum().maxCoeff();
    rigid_rows_norm_ = M0inv.bottomRows(3).cwiseAbs().colwise().sum().maxCoeff();
    elastic_columns_norm_ = n > 3 ? M0.leftCols(n - 3).cwiseAbs().colwise().sum().maxCoeff() : 0.0;
    rigid_rows_dense_.resize(static_cast<std::size_t>(3 * n));
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < n; ++i) rigid_rows_dense_[a * n + i] = M0inv(n - 3 + a, i);
  }
  // Factorize once here so the factorizations own their storage before the hot path.
  lu_.compute(M0);
  if (info.mass_symmetric) llt_.compute(M0);
}

void ModalSystem::factor_mass_blocks(const Eigen::MatrixXd& M0, const Eigen::MatrixXd& C0) {
  const int n = n_;
  // The rigid columns at rest, and M0^-1 as dense blocks of the coupled coordinates: M0 is
  // block diagonal up to a permutation (present, classical: {q1, v1} and {q2, v2, w3}), so
  // is its inverse, and a product with it costs the blocks' sizes squared, not n^2.
  C0_.assign(C0.data(), C0.data() + n * 3);
  Cf_.assign(static_cast<std::size_t>(n * 4), 0.0);  // the kernel writes its pattern only
  std::vector<int> component(static_cast<std::size_t>(n), -1);
  int n_blocks = 0;
  for (int start = 0; start < n; ++start) {
    if (component[start] >= 0) continue;
    std::vector<int> stack{start};
    component[start] = n_blocks;
    while (!stack.empty()) {
      const int r = stack.back();
      stack.pop_back();
      for (int s2 = 0; s2 < n; ++s2)
        if (component[s2] < 0 && (M0(r, s2) != 0 || M0(s2, r) != 0)) {
          component[s2] = n_blocks;
          stack.push_back(s2);
        }
    }
    ++n_blocks;
  }
  block_order_.clear();
  block_starts_.assign(1, 0);
  for (int b = 0; b < n_blocks; ++b) {
    for (int r = 0; r < n; ++r)
      if (component[r] == b) block_order_.push_back(r);
    block_starts_.push_back(static_cast<int>(block_order_.size()));
  }
  block_inverses_.clear();
  for (int b = 0; b < n_blocks; ++b) {
    const int first = block_starts_[b], size = block_starts_[b + 1] - first;
    Eigen::MatrixXd block(size, size);
    for (int i = 0; i < size; ++i)
      for (int j = 0; j < size; ++j) block(i, j) = M0(block_order_[first + i], block_order_[first + j]);
    const Eigen::MatrixXd inverse = block.partialPivLu().inverse();
    for (int i = 0; i < size; ++i) {
      const int coordinate = block_order_[first + i];
      if (coordinate >= n - 3) rigid_rows_[coordinate - (n - 3)] = {first, size, block_inverses_.size()};
      for (int j = 0; j < size; ++j) block_inverses_.push_back(inverse(i, j));  // row-major
    }
  }
  ordered_.assign(static_cast<std::size_t>(4 * n), 0.0);
  block_product_.assign(static_cast<std::size_t>(n), 0.0);
}

Failure kernel_failure(const fk_model_info& info, fk_kernel id, int status, double t) {
  return {kernel_failure_kind(status), kernel_status_message(info, id, status), t};
}

int ModalSystem::fail(FailureKind kind, std::string reason, double t) {
  failure_ = {kind, std::move(reason), t};  // the latest: the one nearest the accepted state
  return -1;
}

int ModalSystem::kernel_failed(fk_kernel id, int status, double t) {
  failure_ = kernel_failure(info_, id, status, t);
  return -1;
}

int ModalSystem::mass(const double* q, double* M) const {
  std::fill(M, M + static_cast<std::size_t>(n_) * n_, 0.0);  // the kernel writes the nonzero entries
  return info_.mass(q, c_.data(), M);
}

int ModalSystem::forcing(double t, const double* q, const double* u, double* f) const {
  std::fill(f, f + n_, 0.0);
  loads_.evaluate(t, loads_buf_.data());
  return info_.forcing(t, q, u, loads_buf_.data(), c_.data(), f);
}

int ModalSystem::kinematics(const double* q, const double* u, double* qdot) const {
  std::fill(qdot, qdot + n_, 0.0);
  return info_.kinematics(q, u, qdot);
}

// rhs's structured solve: udot from M(q) = M0 + dC E^T by Woodbury on M0's blocks; 0, or -1
// with the failure recorded. loads_buf_ holds the loads at t.
int ModalSystem::structured_accelerations(double t, const double* q, const double* u, double* udot) {
  const int n = n_;
  // M = M0 + dC E^T with dC = C(q) - C0 and E^T picking the rigid accelerations a.
  // Woodbury: a = K^-1 E^T M0^-1 f with K = I + E^T M0^-1 dC (3 x 3), then
  // udot = M0^-1 (f - dC a); and det M / det M0 = det K (matrix determinant lemma): it must
  // stay > 0. The generated rigid columns carry the structure of C(q) (each entry sums
  // only the coordinates it contains), so nothing here is n x (n - 3) x 3.
  if (const int s = info_.rigid_columns_forcing(t, q, u, loads_buf_.data(), c_.data(), Cf_.data());
      s != FK_OK)
    return kernel_failed(FK_KERNEL_rigid_columns_forcing, s, t);
  // Everything below works in block order, where each row of M0^-1 (a rigid row of
  // E^T M0^-1 too) is nonzero in its own block only.
  const int* order = block_order_.data();
  double* fo = ordered_.data();
  double* d0 = fo + n;
  double* d1 = d0 + n;
  double* d2 = d1 + n;
  {
    const double* C = Cf_.data();
    const double* fv = C + 3 * n;
    const double* C0 = C0_.data();
    for (int i = 0; i < n; ++i) {
      const int r = order[i];
      fo[i] = fv[r];
      d0[i] = C[r] - C0[r];
      d1[i] = C[n + r] - C0[n + r];
      d2[i] = C[2 * n + r] - C0[2 * n + r];
    }
  }
  double rigid_f[3], K[3][3];  // E^T M0^-1 f (not the state y)
  for (int a = 0; a < 3; ++a) {
    const RigidRow& row = rigid_rows_[a];
    double dots[4] = {};  // four_dots sets all four (sizes 1 and up)
    four_dots(block_inverses_.data() + row.inverse, fo + row.first, n, row.size, dots);
    rigid_f[a] = dots[0];
    for (int b = 0; b < 3; ++b) K[a][b] = dots[1 + b] + (a == b);
  }
  // det K and the adjugate.
  const double k00 = K[0][0], k01 = K[0][1], k02 = K[0][2];
  const double k10 = K[1][0], k11 = K[1][1], k12 = K[1][2];
  const double k20 = K[2][0], k21 = K[2][1], k22 = K[2][2];
  const double a00 = k11 * k22 - k12 * k21, a01 = k02 * k21 - k01 * k22, a02 = k01 * k12 - k02 * k11;
  const double a10 = k12 * k20 - k10 * k22, a11 = k00 * k22 - k02 * k20, a12 = k02 * k10 - k00 * k12;
  const double a20 = k10 * k21 - k11 * k20, a21 = k01 * k20 - k00 * k21, a22 = k00 * k11 - k01 * k10;
  const double det = k00 * a00 + k01 * a10 + k02 * a20;
  if (!(det > 0))
    return fail(FailureKind::singular_mass,
                "det M(q) changed sign from its value at q = 0 (det M/det M0 = " + std::to_string(det) + ")",
                t);
  const double w0 = (a00 * rigid_f[0] + a01 * rigid_f[1] + a02 * rigid_f[2]) / det;
  const double w1 = (a10 * rigid_f[0] + a11 * rigid_f[1] + a12 * rigid_f[2]) / det;
  const double w2 = (a20 * rigid_f[0] + a21 * rigid_f[1] + a22 * rigid_f[2]) / det;
  // udot = M0^-1 (f - dC a), block by block; g = f - dC a in place of f.
  double* g = fo;
  if (n >= kPackedSize) {
    using Vec = Eigen::Map<Eigen::VectorXd>;
    Vec(g, n) -= w0 * Vec(d0, n) + w1 * Vec(d1, n) + w2 * Vec(d2, n);
  } else {
    for (int i = 0; i < n; ++i) g[i] -= d0[i] * w0 + d1[i] * w1 + d2[i] * w2;
  }
  const double* B = block_inverses_.data();
  for (std::size_t b = 0; b + 1 < block_starts_.size(); ++b) {
    const int first = block_starts_[b], size = block_starts_[b + 1] - first;
    const double* gb = g + first;
    const int* to = order + first;
    if (size >= kPackedSize) {
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      Eigen::Map<Eigen::VectorXd> product(block_product_.data(), size);
      product.noalias() =
          Eigen::Map<const RowMajor>(B, size, size) * Eigen::Map<const Eigen::VectorXd>(gb, size);
      for (int i = 0; i < size; ++i) udot[to[i]] = product[i];
    } else {
      small_block_product(B, gb, to, size, udot);
    }
    B += size * size;
  }
  return 0;
}

int ModalSystem::rhs(double t, const double* y, double* dydt) {
  ++rhs_evals_;
  const int n = n_;
  const double* q = y;
  const double* u = y + n;
  if (const int s = info_.kinematics(q, u, dydt); s != FK_OK) return kernel_failed(FK_KERNEL_kinematics, s, t);
  loads_.evaluate(t, loads_buf_.data());
  double* udot = dydt + n;
  Eigen::Map<Eigen::VectorXd> ud(udot, n);

  switch (solve_) {
    case MassSolve::structured: {
      if (structured_accelerations(t, q, u, udot) != 0) return -1;
      break;
    }
    case MassSolve::lu: {
      if (const int s = info_.mass_forcing(t, q, u, loads_buf_.data(), c_.data(), Mf_.data()); s != FK_OK)
        return kernel_failed(FK_KERNEL_mass_forcing, s, t);
      lu_.compute(Mf_.leftCols(n));
      const double det = lu_.determinant();
      if (!(det * det0_sign_ > 0))
        return fail(FailureKind::singular_mass, "det M(q) changed sign from its value at q = 0", t);
      ud.noalias() = lu_.solve(Mf_.col(n));
      break;
    }
    case MassSolve::cholesky: {
      if (const int s = info_.mass_forcing(t, q, u, loads_buf_.data(), c_.data(), Mf_.data()); s != FK_OK)
        return kernel_failed(FK_KERNEL_mass_forcing, s, t);
      bool positive = true;
      if (n <= kSmallCholesky) {
        positive = small_cholesky_solve(Mf_.data(), n, Mf_.data() + n * n, udot);
      } else {
        llt_.compute(Mf_.leftCols(n));
        positive = llt_.info() == Eigen::Success;
        if (positive) ud.noalias() = llt_.solve(Mf_.col(n));
      }
      if (!positive)
        return fail(
            FailureKind::singular_mass,
            "the Cholesky factorization of the symmetric mass matrix failed (M(q) not positive definite)", t);
      break;
    }
    case MassSolve::automatic:
      break;
  }
  for (int i = 0; i < 2 * n; ++i)
    if (!std::isfinite(dydt[i])) return fail(FailureKind::not_finite, "a derivative is not finite", t);
  return 0;
}

int ModalSystem::jacobian(double t, const double* y, double* dfdy, double* dfdt) {
  ++jac_evals_;
  const int n = n_, N = 2 * n;
  double* dy = work_dy_.data();
  if (rhs(t, y, dy) != 0) return -1;
  const double* q = y;
  const double* u = y + n;
  // Rows of q': the kinematics Jacobian. (Kernels write only their pattern: the buffers were
  // zeroed once; J_ is zeroed because D is subtracted from it.) rhs just filled loads_buf_ at t.
  if (const int s = info_.kinematics_jacobian(q, u, Jk_.data()); s != FK_OK)
    return kernel_failed(FK_KERNEL_kinematics_jacobian, s, t);
  // Rows of u': M^-1 ([df/dq | df/du] - [D(udot) | 0]), with df/dq, df/du, D and M from one
  // kernel (JDM_ keeps only the kernel's pattern: J_ is formed apart, D subtracted from it).
  if (const int s = info_.jacobians(t, q, u, loads_buf_.data(), c_.data(), dy + n, JDM_.data()); s != FK_OK)
    return kernel_failed(FK_KERNEL_jacobians, s, t);
  J_ = JDM_.leftCols(2 * n);
  J_.leftCols(n) -= JDM_.middleCols(2 * n, n);
  if (solve_ != MassSolve::lu) lu_.compute(JDM_.rightCols(n));  // the LU path of rhs has just factorized M(q)
  dfdu_ = lu_.solve(J_);
  for (int r = 0; r < N; ++r)
    for (int k = 0; k < N; ++k) dfdy[r * N + k] = r < n ? Jk_(r, k) : dfdu_(r - n, k);
  // dF/dt (when asked for): only the loads depend on t explicitly; a central difference of F in t.
  if (!dfdt) return 0;
  const double h = 1e-6 * std::max(1.0, std::abs(t));
  double* fp = work_fp_.data();
  double* fm = work_fm_.data();
  if (rhs(t + h, y, fp) != 0 || rhs(t - h, y, fm) != 0) return -1;
  for (int i = 0; i < N; ++i) dfdt[i] = (fp[i] - fm[i]) / (2 * h);
  return 0;
}

bool ModalSystem::has_mass_form() const { return solve_ == MassSolve::cholesky && n_ <= kSmallCholesky; }

int ModalSystem::mass_residual(double t, const double* y, const double* udot, bool refactor, double* r) {
  ++rhs_evals_;
  const int n = n_;
  const double* q = y;
  const double* u = y + n;
  loads_.evaluate(t, loads_buf_.data());
  if (const int s = info_.mass_forcing(t, q, u, loads_buf_.data(), c_.data(), Mf_.data()); s != FK_OK)
    return kernel_failed(FK_KERNEL_mass_forcing, s, t);
  if (kept_ldlt_.empty()) {  // once, at the first call (a constructor's allocation would do too)
    kept_ldlt_.assign(static_cast<std::size_t>(n) * n, 0.0);
    kept_inv_d_.assign(static_cast<std::size_t>(n), 0.0);
  }
  const bool factor = refactor || !have_kept_ldlt_;
  if (factor) have_kept_ldlt_ = false;
  if (!small_mass_residual(Mf_.data(), n, udot, factor, kept_ldlt_.data(), kept_inv_d_.data(), r))
    return fail(FailureKind::singular_mass,
                "the Cholesky factorization of the symmetric mass matrix failed (M(q) not positive definite)", t);
  have_kept_ldlt_ = true;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(r[i])) return fail(FailureKind::not_finite, "a derivative is not finite", t);
  return 0;
}

int ModalSystem::model_state(double, const double* y, double* state) {
  std::copy(y, y + 2 * n_, state);
  return 0;
}

int ModalSystem::outputs(const double* y, double* out) const {
  for (int i = 0; i < FK_N_OUTPUTS; ++i) out[i] = 0;
  return info_.outputs(y, y + n_, c_.data(), out);
}

namespace {

// Eigen's rcond of a factorized M, PartialPivLU::rcond() (Higham's estimate of ||M^-1||_1,
// Eigen::internal::rcond_invmatrix_L1_norm_estimate, and rcond_estimate_helper), statement for
// statement with the same solves, in work vectors sized once: the same number, without the
// temporaries it allocates at every sample (mass_rcond is written at every sample). l1_norm is
// ||M||_1 as PartialPivLU::compute forms it.
// x = M^-1 x and x = M^-T x in place, in the steps of PartialPivLU's _solve_impl and
// _solve_impl_transposed (the same numbers as lu.solve(x), lu.adjoint().solve(x)), through the work
// vector t: those allocate when x is their own right-hand side or the solve is transposed.
using Lu = Eigen::PartialPivLU<Eigen::MatrixXd>;
void solve_in_place(const Lu& lu, Eigen::VectorXd& x, Eigen::VectorXd& t) {
  t.noalias() = lu.permutationP() * x;
  lu.matrixLU().triangularView<Eigen::UnitLower>().solveInPlace(t);
  lu.matrixLU().triangularView<Eigen::Upper>().solveInPlace(t);
  x.swap(t);
}
void transposed_solve_in_place(const Lu& lu, Eigen::VectorXd& x, Eigen::VectorXd& t) {
  lu.matrixLU().triangularView<Eigen::Upper>().transpose().solveInPlace(x);
  lu.matrixLU().triangularView<Eigen::UnitLower>().transpose().solveInPlace(x);
  t.noalias() = lu.permutationP().transpose() * x;
  x.swap(t);
}

double rcond_estimate(const Lu& lu, double l1_norm, RcondWork& w) {
  const Eigen::Index n = lu.rows();
  if (n == 0) return std::numeric_limits<double>::infinity();
  if (l1_norm == 0) return 0;
  if (n == 1) return 1;
  w.v.resize(n);
  w.sign.resize(n);
  w.old_sign.resize(n);
  w.t.resize(n);
  w.v = lu.solve(Eigen::VectorXd::Ones(n) / double(n));
  double lower_bound = w.v.lpNorm<1>();
  double old_lower_bound = lower_bound;
  Eigen::Index v_max_abs_index = -1, old_v_max_abs_index = -1;
  for (int k = 0; k < 4; ++k) {
    w.sign = (w.v.array() < 0.0).select(-Eigen::VectorXd::Ones(n), Eigen::VectorXd::Ones(n));
    if (k > 0 && w.sign == w.old_sign) break;
    w.v = w.sign;
    transposed_solve_in_place(lu, w.v, w.t);
    w.v.real().cwiseAbs().maxCoeff(&v_max_abs_index);
    if (v_max_abs_index == old_v_max_abs_index) break;
    w.v = lu.solve(Eigen::VectorXd::Unit(n, v_max_abs_index));
    lower_bound = w.v.lpNorm<1>();
    if (lower_bound <= old_lower_bound) break;
    w.old_sign = w.sign;
    old_v_max_abs_index = v_max_abs_index;
    old_lower_bound = lower_bound;
  }
  double alternating_sign = 1;
  for (Eigen::Index i = 0; i < n; ++i) {
    w.v[i] = alternating_sign * (1.0 + (double(i) / double(n - 1)));
    alternating_sign = -alternating_sign;
  }
  solve_in_place(lu, w.v, w.t);
  const double alternate_lower_bound = (2 * w.v.lpNorm<1>()) / (3 * double(n));
  const double inverse_norm = std::max(lower_bound, alternate_lower_bound);
  return inverse_norm == 0 ? 0.0 : (1.0 / inverse_norm) / l1_norm;
}

}  // namespace

double ModalSystem::factorized_rcond() const {
  return rcond_estimate(lu_, M_.cwiseAbs().colwise().sum().maxCoeff(), rcond_work_);
}

int ModalSystem::mass_health(const double* y, double* det_ratio, double* rcond, const double* M) const {
  // M by the set's per-sample kernel (in lanes) where it has one, as check_conditioning's bound;
  // or the one given (mass_outputs' first part: the same kernel code, the same numbers).
  if (M) {
    std::copy(M, M + static_cast<std::size_t>(n_) * n_, M_.data());
  } else {
    const fk_mass_fn mass = info_.mass_sample ? info_.mass_sample : info_.mass;
    if (const int s = mass(y, c_.data(), M_.data()); s != FK_OK) {
      *det_ratio = *rcond = std::numeric_limits<double>::quiet_NaN();
      return s;
    }
  }
  lu_.compute(M_);
  *det_ratio = lu_.determinant() * det_M0inv_;
  *rcond = factorized_rcond();
  return FK_OK;
}

namespace {

// Lower bounds of rcond_1(M) = 1 / (||M||_1 ||M^-1||_1) for a column-major n x n M, n <= kBoundMax
// (docs/kernel_bench.md, "Whole-run overhead"). Eigen's estimate underestimates ||M^-1||_1, so it is
// never below them. Each is 0 where a pivot is zero or not a number.
//
// The cheap one is the comparison-matrix bound of a triangular factor (Higham, Accuracy and
// Stability of Numerical Algorithms, 2nd ed., Thm. 8.12): for triangular T, |T^-1| <= C(T)^-1 with
// C(T) = |diag T| - |offdiag T|, whose inverse is nonnegative, so ||A^-1 B^-1||_1 <= the largest
// entry of e^T C(A)^-1 C(B)^-1: two triangular solves (O(n^2)) instead of the factors' inverses
// (O(n^3)). It overstates ||M^-1||_1 where the factors' entries cancel; then the explicit inverses'
// bound (the LU's) or the estimate decide.
constexpr int kBoundMax = 40;

double one_norm(const double* M, int n) {
  double norm = 0;
  for (int k = 0; k < n; ++k) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += std::abs(M[i + n * k]);
    norm = std::max(norm, sum);
  }
  return norm;
}

double finite_or_zero(double bound) { return std::isfinite(bound) ? bound : 0.0; }

// ldlt_rcond_bound_n: unrolled at the compile-time sizes, not at the dynamic one.
namespace unrolled {
#define FLEXKANE_UNROLL _Pragma("GCC unroll 40")
#define FLEXKANE_BOUND_ATTRIBUTES
#include "ldlt_rcond_bound.inc"
#undef FLEXKANE_BOUND_ATTRIBUTES
#undef FLEXKANE_UNROLL
}  // namespace unrolled
namespace rolled {
#define FLEXKANE_UNROLL
#define FLEXKANE_BOUND_ATTRIBUTES FLEXKANE_NO_VECTORIZE
#include "ldlt_rcond_bound.inc"
#undef FLEXKANE_BOUND_ATTRIBUTES
#undef FLEXKANE_UNROLL
}  // namespace rolled

// Unrolled up to 11 coordinates; from 13 up the rolled loop is the faster (docs/kernel_bench.md
// "The small factorizations' loops").
template <int Fixed>
double ldlt_rcond_bound_sized(const double* M, int n, double* det) {
  if constexpr (Fixed > 0 && Fixed <= 11)
    return unrolled::ldlt_rcond_bound_n<Fixed>(M, n, det);
  else
    return rolled::ldlt_rcond_bound_n<0>(M, n, det);
}

// From the partial-pivot LU (in a local copy): P M = L U, so ||M^-1||_1 = ||U^-1 L^-1||_1. First
// the comparison bound (C(U)^T y = e, C(L)^T z = y, max z); where it does not reach `enough`, also
// ||U^-1||_1 ||L^-1||_1 by the inverses' columns, and the larger bound. *det = det M. parts (if
// not null): the comparison bound and the inverses' (0 where not formed).
template <int Fixed>
double lu_rcond_bound_n(const double* M, int n_any, double* det, double enough, double* parts) {
  const int n = Fixed > 0 ? Fixed : n_any;
  *det = 0;
  if (n > kBoundMax) return 0;
  double a[kBoundMax * kBoundMax];
  std::copy(M, M + n * n, a);
  const double norm = one_norm(a, n);
  double d = 1;
  for (int k = 0; k < n; ++k) {
    int p = k;
    double best = std::abs(a[k + n * k]);
    for (int i = k + 1; i < n; ++i)
      if (std::abs(a[i + n * k]) > best) {
        best = std::abs(a[i + n * k]);
        p = i;
      }
    if (!(best > 0) || !std::isfinite(best)) return 0;
    if (p != k) {
      for (int j = 0; j < n; ++j) std::swap(a[k + n * j], a[p + n * j]);
      d = -d;
    }
    const double pivot = a[k + n * k], inv = 1.0 / pivot;
    d *= pivot;
    for (int i = k + 1; i < n; ++i) a[i + n * k] *= inv;
    for (int j = k + 1; j < n; ++j) {
      const double akj = a[k + n * j];
#pragma GCC unroll 8
      for (int i = k + 1; i < n; ++i) a[i + n * j] -= a[i + n * k] * akj;
    }
  }
  *det = d;
  double x[kBoundMax];
  for (int i = 0; i < n; ++i) {  // C(U)^T y = e: lower, diagonal |u_ii|
    double s = 1;
#pragma GCC unroll 8
    for (int k = 0; k < i; ++k) s += std::abs(a[k + n * i]) * x[k];
    x[i] = s / std::abs(a[i + n * i]);
  }
  double comparison = 0;
  for (int i = n - 1; i >= 0; --i) {  // C(L)^T z = y: upper, unit diagonal
    double s = x[i];
#pragma GCC unroll 8
    for (int k = i + 1; k < n; ++k) s += std::abs(a[k + n * i]) * x[k];
    x[i] = s;
    comparison = std::max(comparison, s);
  }
  const double cheap = finite_or_zero(1.0 / (norm * comparison));
  if (parts) parts[0] = cheap, parts[1] = 0;
  if (cheap >= enough) return cheap;
  double u_inv = 0, l_inv = 0;
  for (int j = 0; j < n; ++j) {
    // Column j of U^-1: U x = e_j, rows j .. 0.
    x[j] = 1.0 / a[j + n * j];
    double sum = std::abs(x[j]);
    for (int i = j - 1; i >= 0; --i) {
      double s = 0;
      for (int k = i + 1; k <= j; ++k) s -= a[i + n * k] * x[k];
      x[i] = s / a[i + n * i];
      sum += std::abs(x[i]);
    }
    u_inv = std::max(u_inv, sum);
    // Column j of L^-1 (unit lower): L x = e_j, rows j .. n - 1.
    x[j] = 1;
    sum = 1;
    for (int i = j + 1; i < n; ++i) {
      double s = 0;
      for (int k = j; k < i; ++k) s -= a[i + n * k] * x[k];
      x[i] = s;
      sum += std::abs(s);
    }
    l_inv = std::max(l_inv, sum);
  }
  const double inverses = finite_or_zero(1.0 / (norm * u_inv * l_inv));
  if (parts) parts[1] = inverses;
  return std::max(cheap, inverses);
}

// The sets' sizes n = mu1 + mu2 + 3 of 0x1, 1x2, 2x3, 2x5, 3x5, 4x8 and 6x10 at compile time.
#define FLEXKANE_BOUND_SIZES(call) \
  switch (n) {                     \
    case 4:                        \
      return call(4);              \
    case 6:                        \
      return call(6);              \
    case 8:                        \
      return call(8);              \
    case 10:                       \
      return call(10);             \
    case 11:                       \
      return call(11);             \
    case 15:                       \
      return call(15);             \
    case 19:                       \
      return call(19);             \
    default:                       \
      return call(0);              \
  }

double lu_rcond_bound(const double* M, int n, double* det, double enough, double* parts = nullptr) {
#define FLEXKANE_LU_BOUND(N) lu_rcond_bound_n<N>(M, n, det, enough, parts)
  FLEXKANE_BOUND_SIZES(FLEXKANE_LU_BOUND)
#undef FLEXKANE_LU_BOUND
}

double ldlt_rcond_bound(const double* M, int n, double* det) {
#define FLEXKANE_LDLT_BOUND(N) ldlt_rcond_bound_sized<N>(M, n, det)
  FLEXKANE_BOUND_SIZES(FLEXKANE_LDLT_BOUND)
#undef FLEXKANE_LDLT_BOUND
}
#undef FLEXKANE_BOUND_SIZES

}  // namespace

double ModalSystem::structured_rcond_bound(const double* M, double* det) const {
  *det = 0;
  if (solve_ != MassSolve::structured) return 0;
  const int n = n_;
  const double* C = M + static_cast<std::size_t>(n) * (n - 3);  // M's rigid columns, C(q)
  const double* C0 = C0_.data();
  const double* R = rigid_rows_dense_.data();  // E^T M0^-1, 3 x n row-major
  // In one pass over each rigid column: ||M||_1 (the elastic columns are M0's), ||dC||_1 with
  // dC = C(q) - C0, and K = I + E^T M0^-1 dC (as in rhs).
  double norm = elastic_columns_norm_, dc_norm = 0, K[3][3];
  for (int c = 0; c < 3; ++c) {
    double sum = 0, dsum = 0, k0 = 0, k1 = 0, k2 = 0;
    for (int i = 0; i < n; ++i) {
      const double v = C[i + n * c], dv = v - C0[i + n * c];
      sum += std::abs(v);
      dsum += std::abs(dv);
      k0 += R[i] * dv;
      k1 += R[n + i] * dv;
      k2 += R[2 * n + i] * dv;
    }
    norm = std::max(norm, sum);
    dc_norm = std::max(dc_norm, dsum);
    K[0][c] = k0 + (c == 0);
    K[1][c] = k1 + (c == 1);
    K[2][c] = k2 + (c == 2);
  }
  const double adj[3][3] = {{K[1][1] * K[2][2] - K[1][2] * K[2][1], K[0][2] * K[2][1] - K[0][1] * K[2][2],
                             K[0][1] * K[1][2] - K[0][2] * K[1][1]},
                            {K[1][2] * K[2][0] - K[1][0] * K[2][2], K[0][0] * K[2][2] - K[0][2] * K[2][0],
                             K[0][2] * K[1][0] - K[0][0] * K[1][2]},
                            {K[1][0] * K[2][1] - K[1][1] * K[2][0], K[0][1] * K[2][0] - K[0][0] * K[2][1],
                             K[0][0] * K[1][1] - K[0][1] * K[1][0]}};
  const double d = K[0][0] * adj[0][0] + K[0][1] * adj[1][0] + K[0][2] * adj[2][0];
  if (!(d > 0)) return 0;
  *det = d;
  double k_inv_norm = 0;  // ||K^-1||_1 = ||adj K||_1 / det K
  for (int c = 0; c < 3; ++c)
    k_inv_norm = std::max(k_inv_norm, std::abs(adj[0][c]) + std::abs(adj[1][c]) + std::abs(adj[2][c]));
  k_inv_norm /= d;
  // ||M^-1||_1 <= ||M0^-1|| + ||M0^-1|| ||dC|| ||K^-1|| ||E^T M0^-1|| (Woodbury, 1-norms).
  const double inverse_norm = m0inv_norm_ * (1 + dc_norm * k_inv_norm * rigid_rows_norm_);
  return finite_or_zero(1.0 / (norm * inverse_norm));
}

ModalSystem::RcondBounds ModalSystem::rcond_lower_bounds() const {
  double det = 0;
  RcondBounds b;
  b.structured = structured_rcond_bound(M_.data(), &det);
  if (info_.mass_symmetric) b.ldlt = ldlt_rcond_bound(M_.data(), n_, &det);
  double parts[2] = {};
  lu_rcond_bound(M_.data(), n_, &det, std::numeric_limits<double>::infinity(), parts);
  b.lu_comparison = parts[0];
  b.lu_inverses = parts[1];
  return b;
}

double ModalSystem::rcond_lower_bound() const {
  const RcondBounds b = rcond_lower_bounds();
  return std::max({b.structured, b.ldlt, b.lu_comparison, b.lu_inverses});
}

int ModalSystem::check_conditioning(double t, const double* y, double* det_ratio, double* rcond, bool values,
                                    const double* M) {
  if (!values) {
    // The floor cleared by the bound (with a factor 2 for the rounding of both figures) is the
    // floor cleared by the estimate, which is never below the bound: no estimate needed. Else the
    // estimate decides, as with the column. M by the set's per-sample kernel (in lanes), else by
    // mass (kernel_abi.h: the optional row); either is M(q) to rounding.
    // (M given: mass_sample's, from mass_outputs.)
    if (!M) {
      const fk_kernel sample_mass = info_.mass_sample ? FK_KERNEL_mass_sample : FK_KERNEL_mass;
      const fk_mass_fn mass = info_.mass_sample ? info_.mass_sample : info_.mass;
      if (const int s = mass(y, c_.data(), M_.data()); s != FK_OK) {
        *det_ratio = *rcond = std::numeric_limits<double>::quiet_NaN();
        return kernel_failed(sample_mass, s, t);
      }
      M = M_.data();
    }
    // Present and classical first by the structured solve's Woodbury form, a symmetric M
    // (present-sym, the field models) by its L D L^T: the cheapest bound of each.
    double det = 0;
    const double enough = 2 * rcond_floor_;
    if (structured_rcond_bound(M, &det) >= enough) {
      *det_ratio = det;
      *rcond = std::numeric_limits<double>::quiet_NaN();
      return 0;
    }
    if ((info_.mass_symmetric && ldlt_rcond_bound(M, n_, &det) >= enough) ||
        lu_rcond_bound(M, n_, &det, enough) >= enough) {
      *det_ratio = det * det_M0inv_;
      *rcond = std::numeric_limits<double>::quiet_NaN();
      return 0;
    }
    if (M != M_.data()) std::copy(M, M + static_cast<std::size_t>(n_) * n_, M_.data());
    lu_.compute(M_);
    *det_ratio = lu_.determinant() * det_M0inv_;
    *rcond = factorized_rcond();
  } else if (const int s = mass_health(y, det_ratio, rcond, M); s != FK_OK) {
    return kernel_failed(info_.mass_sample ? FK_KERNEL_mass_sample : FK_KERNEL_mass, s, t);
  }
  if (*rcond < rcond_floor_) {
    std::ostringstream o;
    o << "the mass matrix is near singular (rcond " << *rcond << " below the floor " << rcond_floor_ << ")";
    return fail(FailureKind::singular_mass, o.str(), t);
  }
  return 0;
}

int ModalSystem::sample(double t, const double* y, double* out, double* det_ratio, double* rcond, bool values,
                        bool* healthy) {
  if (info_.mass_outputs) {
    const int n = n_;
    double* MO = mass_outputs_.data();
    if (info_.mass_outputs(y, y + n, c_.data(), MO) == FK_OK) {
      for (int i = 0; i < FK_N_OUTPUTS; ++i) out[i] = MO[n * n + i];
      // The check of mass_sample's M in MO, with the columns (mass_health) or without.
      *healthy = check_conditioning(t, y, det_ratio, rcond, values, MO) == 0;
      return FK_OK;
    }
    // A state where a kernel has no value: the two kernels in turn say which one and why, as
    // without the row.
  }
  if (const int s = outputs(y, out); s != FK_OK) return s;
  *healthy = check_conditioning(t, y, det_ratio, rcond, values) == 0;
  return FK_OK;
}

double ModalSystem::mass_smallest_singular_value(const double* y) const {
  check_kernel_status(info_, FK_KERNEL_mass, info_.mass(y, c_.data(), M_.data()));
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M_);
  return svd.singularValues().minCoeff();
}

std::vector<double> ModalSystem::initial_state(const Scene& scene) const {
  const int n = n_;
  std::vector<double> y(static_cast<std::size_t>(2 * n), 0.0);
  const Initial& in = scene.initial;
  y[n - 3] = in.x;
  y[n - 2] = in.y;
  y[n - 1] = in.theta;
  const double c = std::cos(in.theta), s = std::sin(in.theta);
  y[2 * n - 3] = c * in.vx + s * in.vy;   // v1 = v_O . a1
  y[2 * n - 2] = -s * in.vx + c * in.vy;  // v2 = v_O . a2
  y[2 * n - 1] = in.omega;
  return y;
}

// ---------------------------------------------------------------- condensed stretch

CondensedStretch::CondensedStretch(ModalSystem& full, const Scene* prescribed)
    : sys_(full),
      info_(full.info()),
      motion_(prescribed ? std::make_unique<PrescribedMotion>(*prescribed) : nullptr),
      n_(full.n()),
      m_(full.info().n_stretch),
      rows_(prescribed ? full.n() - 3 : full.n()),
      nr_(rows_ - full.info().n_stretch) {
  if (m_ == 0) throw ModelError("a quasi-static stretch treatment needs stretch modes (the model has none)");
  contraction_ = is_field_variant(parse_variant(info_.variant)) ? 0.03 : 3e-4;  // solve(): why
  q1_.assign(m_, 0.0);
  accel_.assign(nr_, 0.0);
  q1_good_ = q1_;
  accel_good_ = accel_;
  q_.assign(n_, 0.0);
  u_.assign(n_, 0.0);
  a_.assign(n_, 0.0);
  fk_.assign(n_, 0.0);
  loads_.assign(std::max(1, info_.n_loads), 0.0);
  JDM_ = Eigen::MatrixXd::Zero(n_, 4 * n_);
  Mf_.assign(n_ * (n_ + 1), 0.0);
  J_ = Eigen::MatrixXd::Zero(rows_, rows_);
  G_ = Eigen::VectorXd::Zero(rows_);
  dz_ = Eigen::VectorXd::Zero(rows_);
  chord_.lu.compute(Eigen::MatrixXd::Identity(rows_, rows_));  // owns its storage before the hot path
  sample_chord_ = chord_;
  q1_expand_ = q1_;
  accel_expand_ = accel_;
  jacobian_work_.assign(static_cast<std::size_t>(4 * dimension()), 0.0);
}

int CondensedStretch::fail(FailureKind kind, std::string reason, double t) {
  failure_ = {kind, std::move(reason), t};
  return -1;
}

int CondensedStretch::kernel_failed(fk_kernel id, int status, double t) {
  failure_ = kernel_failure(info_, id, status, t);
  return -1;
}

std::vector<double> CondensedStretch::integrated_state(const std::vector<double>& y) const {
  std::vector<double> yr(static_cast<std::size_t>(dimension()), 0.0);  // no drive work yet
  for (int i = 0; i < nr_; ++i) {
    yr[i] = y[m_ + i];
    yr[nr_ + i] = y[n_ + m_ + i];
  }
  return yr;
}

// q_ and u_ from the integrated state y_r with q1dot = 0, and the loads at t; under a prescribed
// motion also its rigid coordinates, speeds and accelerations.
void CondensedStretch::set_given_state(double t, const double* yr) {
  const int n = n_, m = m_, nr = nr_;
  sys_.loads_at(t, loads_.data());
  for (int i = 0; i < nr; ++i) {
    q_[m + i] = yr[i];
    u_[m + i] = yr[nr + i];
  }
  for (int i = 0; i < m; ++i) u_[i] = 0.0;  // q1dot = 0
  if (motion_) {  // the rigid coordinates, speeds and accelerations are given
    rigid_ = motion_->at(t);
    const RigidMotion& r = rigid_;
    const double q[3] = {r.x, r.y, r.theta}, u[3] = {r.v1, r.v2, r.omega}, a[3] = {r.v1_dot, r.v2_dot, r.omega_dot};
    for (int k = 0; k < 3; ++k) {
      q_[n - 3 + k] = q[k];
      u_[n - 3 + k] = u[k];
      a_[n - 3 + k] = a[k];
    }
  }
}

// The iteration matrix J = dG/dz at the current iterate (M in Mf_), factorized into chord; 0, or
// -1 with the failure recorded.
int CondensedStretch::refactorize(double t, const double* c, Chord& chord) {
  const int n = n_, m = m_, nr = nr_, rows = rows_;
  const double* M = Mf_.data();
  // dG/dq1_k = D(a)[:, k] - df/dq1_k and dG/daccel_k = M[:, m + k], with df/dq and D from
  // the kernel set's own Jacobians (analytic for the truncated variants). A unit difference
  // of f in q1, which this once used, is exact only where f is affine in q1 (present,
  // classical); the field models' forcing is not, and Newton with that matrix stalled
  // (singular_mass, docs/field_models.md).
  if (const int s = info_.jacobians(t, q_.data(), u_.data(), loads_.data(), c, a_.data(), JDM_.data());
      s != FK_OK)
    return kernel_failed(FK_KERNEL_jacobians, s, t);
  const double* dfdq = JDM_.data();
  const double* D = JDM_.data() + 2 * n * n;
  for (int k = 0; k < m; ++k)
    for (int r = 0; r < rows; ++r) J_(r, k) = D[r + n * k] - dfdq[r + n * k];
  for (int k = 0; k < nr; ++k)
    for (int r = 0; r < rows; ++r) J_(r, m + k) = M[r + n * (m + k)];
  chord.lu.compute(J_);
  chord.valid = true;
  ++factorizations_;
  return 0;
}

int CondensedStretch::solve(double t, const double* yr, double* q1, double* accel, Chord& chord) {
  const int n = n_, m = m_, nr = nr_;
  const double* c = sys_.constants().data();
  set_given_state(t, yr);
  const int rows = rows_;
  bool refactor = !chord.valid;
  double last_step = 0;  // the previous iteration's step, in units of the tolerance
  for (int it = 0; it < 30; ++it) {
    ++newton_;
    for (int i = 0; i < m; ++i) q_[i] = q1[i];
    for (int i = 0; i < m; ++i) a_[i] = 0.0;  // q1ddot = 0
    for (int i = 0; i < nr; ++i) a_[m + i] = accel[i];
    // [M | f] in one call (pattern only: Mf_ was zeroed once).
    if (const int s = info_.mass_forcing(t, q_.data(), u_.data(), loads_.data(), c, Mf_.data()); s != FK_OK)
      return kernel_failed(FK_KERNEL_mass_forcing, s, t);
    const double* M = Mf_.data();
    const double* f = M + n * n;
    // Residual G = M a - f over the solved rows (with q1ddot = 0, and a prescribed motion's
    // rigid accelerations); unknowns z = [q1; accel].
    for (int r = 0; r < rows; ++r) {
      double s = -f[r];
      for (int k = m; k < n; ++k) s += M[r + n * k] * a_[k];
      G_[r] = s;
    }
    if (refactor && refactorize(t, c, chord) != 0) return -1;
    dz_.noalias() = chord.lu.solve(G_);
    double step = 0, size = 0;
    for (int i = 0; i < m; ++i) {
      q1[i] -= dz_[i];
      step = std::max(step, std::abs(dz_[i]));
      size = std::max(size, std::abs(q1[i]));
    }
    double astep = 0, asize = 0;
    for (int i = 0; i < nr; ++i) {
      accel[i] -= dz_[m + i];
      astep = std::max(astep, std::abs(dz_[m + i]));
      asize = std::max(asize, std::abs(accel[i]));
    }
    if (!std::isfinite(step) || !std::isfinite(astep)) {
      chord.valid = false;
      return fail(FailureKind::not_finite, "the condensed stretch solve diverged", t);
    }
    // Rounding sets the floor: J's condition (~cond M0, 1e5) times eps relative to q1 and to
    // the accelerations; 1e-10 relative (with 1e-12 m of stretch) stays above it. The chord
    // iteration is only accepted while it contracts by 4x a step, so the error left after a
    // step is at most a third of that step.
    const double rel = std::max(step / (1e-10 * size + 1e-12), astep / (1e-10 * (1 + asize)));
    if (rel <= 1) return 0;  // the step is within the tolerance
    // From the second iteration on, the observed contraction theta bounds the error left after
    // this step by theta / (1 - theta) times the step (Hairer & Wanner, IV.8).
    if (it > 0 && rel < 0.5 * last_step) {
      const double theta = rel / last_step;
      if (theta / (1 - theta) * rel <= 1) return 0;
    }
    // A kept matrix that contracts too slowly (or an iteration that is not converging) is
    // refactorized at the current iterate: that step is then Newton's. How slowly is a matter
    // of what a refactorization costs against an iteration (one mass_forcing call): the
    // truncated variants (forcing affine in q1, cheap Jacobians) ask a contraction of 3000x a
    // step, so that the error estimate above accepts the second iterate; the field models
    // (forcing nonlinear in q1) 0.03. Both were measured as the cheapest (docs/field_models.md,
    // "Condensed stretch").
    const double kContraction = contraction_;
    refactor = it > 0 && rel > kContraction * last_step;
    last_step = rel;
  }
  chord.valid = false;
  return fail(FailureKind::singular_mass,
              "the condensed stretch equations did not converge in 30 Newton iterations", t);
}

int CondensedStretch::rhs(double t, const double* yr, double* dyr) {
  ++rhs_evals_;
  if (solve(t, yr, q1_.data(), accel_.data(), chord_) != 0) {
    // The step will be retried shorter: start the next solve from the last converged one.
    q1_ = q1_good_;
    accel_ = accel_good_;
    return -1;
  }
  std::copy(q1_.begin(), q1_.end(), q1_good_.begin());
  std::copy(accel_.begin(), accel_.end(), accel_good_.begin());
  return derivatives(t, accel_.data(), dyr);
}

int CondensedStretch::rhs_for_output(double t, const double* yr, double* dyr) {
  ++rhs_evals_;
  // From copies of the warm start and the kept matrix (as model_state does).
  q1_expand_ = q1_;
  accel_expand_ = accel_;
  sample_chord_ = chord_;
  if (solve(t, yr, q1_expand_.data(), accel_expand_.data(), sample_chord_) != 0) return -1;
  return derivatives(t, accel_expand_.data(), dyr);
}

int CondensedStretch::derivatives(double t, const double* accel, double* dyr) {
  // Kinematics of the reduced coordinates (at the q_, u_ the solve left), then their
  // accelerations.
  std::vector<double>& qdot = fk_;
  if (const int s = info_.kinematics(q_.data(), u_.data(), qdot.data()); s != FK_OK)
    return kernel_failed(FK_KERNEL_kinematics, s, t);
  for (int i = 0; i < nr_; ++i) {
    dyr[i] = qdot[m_ + i];
    dyr[nr_ + i] = accel[i];
  }
  if (motion_) {
    // The drive's power: its loads from the rigid rows, (F1, F2, T_A) = M_r a - f_r, with the
    // [M | f] of the solve's last iterate (within its tolerance of the solution) and a from it.
    const int n = n_;
    const double* M = Mf_.data();
    const double* f = M + n * n;
    for (int i = 0; i < nr_; ++i) a_[m_ + i] = accel[i];
    double g[3];
    for (int k = 0; k < 3; ++k) {
      const int r = n - 3 + k;
      double s = -f[r];
      for (int j = m_; j < n; ++j) s += M[r + n * j] * a_[j];
      g[k] = s;
    }
    const double torque = g[2] + motion_->hub_radius() * g[1];
    dyr[2 * nr_] = torque * rigid_.omega;
  }
  for (int i = 0; i < dimension(); ++i)
    if (!std::isfinite(dyr[i])) return fail(FailureKind::not_finite, "a derivative is not finite", t);
  return 0;
}

int CondensedStretch::model_state(double t, const double* yr, double* y) {
  // Started from the latest solution and matrix, but with copies of both: sampling leaves the
  // integration's iterates and kept matrix as they were, so that the trajectory (and the step
  // count) does not depend on where or how often it is sampled.
  q1_expand_ = q1_;
  accel_expand_ = accel_;
  sample_chord_ = chord_;
  if (solve(t, yr, q1_expand_.data(), accel_expand_.data(), sample_chord_) != 0) return -1;
  for (int i = 0; i < 2 * n_; ++i) y[i] = 0.0;
  for (int i = 0; i < m_; ++i) y[i] = q1_expand_[i];
  for (int i = 0; i < nr_; ++i) {
    y[m_ + i] = yr[i];
    y[n_ + m_ + i] = yr[nr_ + i];
  }
  if (motion_) {  // the solve left the motion at t in q_ and u_
    for (int k = n_ - 3; k < n_; ++k) {
      y[k] = q_[k];
      y[n_ + k] = u_[k];
    }
  }
  return 0;
}

int CondensedStretch::jacobian(double t, const double* yr, double* dfdy, double* dfdt) {
  return central_difference_jacobian(*this, t, yr, dfdy, dfdt, jacobian_work_.data());
}

int central_difference_jacobian(OdeSystem& system, double t, const double* y, double* dfdy, double* dfdt,
                                double* work) {
  const int N = system.dimension();
  double* yp = work;
  double* fp = yp + N;
  double* fm = fp + N;
  double* f0 = fm + N;
  if (system.rhs(t, y, f0) != 0) return -1;
  for (int k = 0; k < N; ++k) {
    const double step = 1e-7 * std::max(1.0, std::abs(y[k]));
    std::copy(y, y + N, yp);
    yp[k] = y[k] + step;
    if (system.rhs(t, yp, fp) != 0) return -1;
    yp[k] = y[k] - step;
    if (system.rhs(t, yp, fm) != 0) return -1;
    for (int r = 0; r < N; ++r) dfdy[r * N + k] = (fp[r] - fm[r]) / (2 * step);
  }
  if (!dfdt) return 0;  // not asked for
  const double time_step = 1e-6 * std::max(1.0, std::abs(t));
  if (system.rhs(t + time_step, y, fp) != 0 || system.rhs(t - time_step, y, fm) != 0) return -1;
  for (int r = 0; r < N; ++r) dfdt[r] = (fp[r] - fm[r]) / (2 * time_step);
  return 0;
}

}  // namespace flexkane
