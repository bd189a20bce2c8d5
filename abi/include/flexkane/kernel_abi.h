/* flexkane kernel ABI: the flat C interface between emitted kernels and the runtime.
 *
 * A kernel set is the code emitted for one model (variant, stretch modes mu1, bending
 * modes mu2, load terms). Every symbol carries the model prefix fk_<model>_.
 *
 * Layout, with n = mu1 + mu2 + 3:
 *   q (n)  generalized coordinates  q1_1..q1_mu1 (m), q2_1..q2_mu2 (m), x*, y* (m, in N), theta (rad)
 *   u (n)  generalized speeds       q1dot_1.., q2dot_1.. (m/s), v1, v2 (m/s, in frame A), w3 (rad/s)
 *   loads  T (N m, about a3 at x = dT), Ra1, Ra2 (N, force at x = dR along a1, a2),
 *          Rn1, Rn2 (N, force at x = dR along n1, n2) -- only the ones the model carries
 *   p      model parameters: properties (rho kg/m, EA N, EI N m^2, L m, dT m, dR m) and the
 *          modal integrals and point values described by fk_param_info
 *   c      constants: fk_<model>_constants(p, c) computes them once per parameter set;
 *          every other kernel reads c, never p.
 *
 * The equations of motion are  qdot = kinematics(q, u),  M(q) udot = f(t, q, u, loads).
 * Matrices are column-major. Kernels write only the structurally nonzero entries of their
 * output (listed in the pattern of fk_model_info): zero-fill an output buffer once.
 *
 * Every kernel returns a status: FK_OK (0) when its output is valid, else why not
 * (FK_OUT_OF_DOMAIN: the state or parameters lie outside the model's domain, e.g. where exact
 * kinematics have no value). The runtime checks the status of every call: a non-zero status
 * is a KernelError naming the kernel and the model, or, during a run, the failure kind
 * "out_of_domain" (any other status: "kernel_failed") that the run reports. A kernel that
 * fails may have written part of its output. (ABI 1 returned an int that no caller read.)
 *
 * Every kernel is a row of FK_KERNEL_TABLE below: the table declares fk_model_info's members,
 * the generator emits one function per row, and the runtime lists and checks kernel sets by it.
 *
 * The combined kernels (mass_forcing, rigid_columns_forcing, jacobians) compute what the runtime
 * needs together in one scope, so that the subexpressions the single kernels share (the trig of
 * theta, products of coordinates, speeds and constants) are computed once; their output is the
 * single kernels' outputs side by side ([M | f] is n x (n + 1), column n holding f) and equals
 * them to rounding. The single kernels stay for callers that need one output.
 * (ABI 3 added them; ABI 2 had the single kernels only.)
 *
 * mass_sample is M(q) for the runtime's per-sample conditioning check only: equal to mass to
 * rounding (another summation order, e.g. SIMD lanes). It is the one optional row: a set may
 * leave its function null, and the runtime then calls mass. Set-up, linearization and the
 * integration always call mass, so a set's dynamics do not depend on this row. (ABI 4 added it.)
 *
 * mass_outputs is the per-sample pair in one call: mass_sample's M(q) (n x n, column-major) in
 * out[0 .. n*n), then the outputs kernel's FK_OUTPUT_* entries in out[n*n .. n*n + FK_N_OUTPUTS).
 * Both equal mass_sample's and outputs' to rounding: a field set integrates M and the outputs in
 * one pass over the nodes and may take the kinetic energy u^T M u / 2 and the momenta (M u's
 * rigid rows) from that M. It is optional too: null means mass_sample, then outputs. (ABI 5.)
 */
#ifndef FLEXKANE_KERNEL_ABI_H
#define FLEXKANE_KERNEL_ABI_H

#ifdef __cplusplus
extern "C" {
#endif

#define FK_ABI_VERSION 5

/* A kernel's return value. */
#define FK_OK 0            /* the output is valid */
#define FK_OUT_OF_DOMAIN 1 /* no value at this state or these parameters (the model's domain) */

/* A mode function factor: field 1 = stretch s (axial mode functions), 2 = bending u2;
 * mode is 1-based; derivative is the order of d/dx (x in m). A tapered beam's kernels (issue 27)
 * also carry the beam's properties along x as factors of their integrals: field FK_FIELD_RHO,
 * FK_FIELD_EA or FK_FIELD_EI (mode 0, derivative 0) is rho(x) (kg/m), EA(x) (N) or EI(x) (N m^2)
 * from the scene's tables. */
#define FK_FIELD_RHO 3
#define FK_FIELD_EA 4
#define FK_FIELD_EI 5
typedef struct fk_spatial_factor {
  int field;
  int mode;
  int derivative;
} fk_spatial_factor;

/* One term coefficient * L^power_of_L * x^power_of_x of a weight polynomial. */
typedef struct fk_weight_term {
  double coefficient;
  int power_of_L;
  int power_of_x;
} fk_weight_term;

typedef enum fk_param_kind {
  FK_PARAM_PROPERTY = 0,    /* rho, EA, EI, L, dT, dR: given by the scene */
  FK_PARAM_INTEGRAL = 1,    /* int_0^upper weight(x) * prod factors(x) dx */
  FK_PARAM_POINT_VALUE = 2, /* the single factor evaluated at the location */
  FK_PARAM_NODE_VALUE = 3   /* the single factor at x = node * (the location's x): a node of a
                               quadrature rule that the kernel itself applies at run time */
} fk_param_kind;

typedef enum fk_location {
  FK_LOCATION_NONE = 0,
  FK_LOCATION_L = 1,      /* x = L, the right end */
  FK_LOCATION_TORQUE = 2, /* x = dT */
  FK_LOCATION_FORCE = 3,  /* x = dR */
  FK_LOCATION_SPAN_FROM = 4, /* x = dD0, where a distributed load starts */
  FK_LOCATION_SPAN_TO = 5    /* x = dD1, where it ends */
} fk_location;

#define FK_MAX_FACTORS 4
#define FK_MAX_WEIGHT_TERMS 2

/* An integral is  int_0^upper w(x) prod factors(x) dx  with the weight
 *   w(x) = sum of weight terms                                (n_tail_factors == 0; none: 1)
 *   w(x) = int_x^L xi^tail_power_of_x prod tail_factors(xi) dxi (n_tail_factors > 0)
 * The second form comes from swapping the order of a double integral whose outer
 * integrand holds mode functions. A point value is its single factor at the location. */
typedef struct fk_param_info {
  const char* name;
  int kind;     /* fk_param_kind */
  int location; /* upper limit of an integral, or where a point value is taken */
  int n_factors;
  fk_spatial_factor factors[FK_MAX_FACTORS];
  int n_weight_terms; /* 0 means weight 1 */
  fk_weight_term weight[FK_MAX_WEIGHT_TERMS];
  int n_tail_factors;
  fk_spatial_factor tail_factors[FK_MAX_FACTORS];
  int tail_power_of_x;
  double node; /* FK_PARAM_NODE_VALUE: x / (the location's x), in [0, 1]; 0 otherwise */
} fk_param_info;

/* Structurally nonzero entries of a column-major rows x cols output. */
typedef struct fk_pattern {
  int rows;
  int cols;
  int nnz;
  const int* index; /* column-major linear indices, ascending */
} fk_pattern;

typedef int (*fk_constants_fn)(const double* p, double* c);
typedef int (*fk_mass_fn)(const double* q, const double* c, double* M);
typedef int (*fk_forcing_fn)(double t, const double* q, const double* u, const double* loads,
                             const double* c, double* f);
typedef int (*fk_mass_jacobian_fn)(const double* q, const double* c, const double* a, double* D);
typedef int (*fk_kinematics_fn)(const double* q, const double* u, double* qdot);
typedef int (*fk_kinematics_jacobian_fn)(const double* q, const double* u, double* J);
typedef int (*fk_outputs_fn)(const double* q, const double* u, const double* c, double* out);
typedef int (*fk_jacobians_fn)(double t, const double* q, const double* u, const double* loads, const double* c,
                               const double* a, double* out);

/* Names of the outputs kernel's entries, in order. */
#define FK_OUTPUT_TIP_LATERAL 0 /* u2(L), m, frame A */
#define FK_OUTPUT_TIP_AXIAL 1   /* u1(L), m, frame A */
#define FK_OUTPUT_MOMENTUM_N1 2 /* linear momentum, kg m/s, frame N */
#define FK_OUTPUT_MOMENTUM_N2 3
#define FK_OUTPUT_ANGULAR_MOMENTUM 4 /* about O*, along n3, kg m^2/s */
#define FK_OUTPUT_KINETIC_ENERGY 5   /* J */
#define FK_OUTPUT_STRAIN_ENERGY 6    /* J */
#define FK_N_OUTPUTS 7

/* The kernel table: one row per kernel of a set, in the order of fk_model_info's members.
 *   X(name, function type, parameter list, argument list, rows, cols, description)
 * The last parameter is the kernel's output, a column-major rows x cols array (`out` in the
 * argument list, which names the inputs as the parameter list does); rows and cols are C
 * expressions in n (coordinates), n_constants and FK_N_OUTPUTS. The generator emits one
 * function fk_<model>_<name> per row; the runtime lists, calls and checks kernels by it
 * (flexkane/kernels.hpp). Adding a kernel: a row here and its expressions in the generator
 * (generator/src/emit.cpp). */
#define FK_KERNEL_TABLE(X)                                                                           \
  X(constants, fk_constants_fn, (const double* p, double* c), (p, out), n_constants, 1,               \
    "c(p): every subexpression in the parameters alone, once per parameter set")                     \
  X(mass, fk_mass_fn, (const double* q, const double* c, double* M), (q, c, out), n, n, "M(q)")      \
  X(mass_rigid_columns, fk_mass_fn, (const double* q, const double* c, double* C), (q, c, out), n, 3, \
    "the last three columns of M(q), those of v1dot, v2dot, w3dot")                                  \
  X(forcing, fk_forcing_fn,                                                                          \
    (double t, const double* q, const double* u, const double* loads, const double* c, double* f),   \
    (t, q, u, loads, c, out), n, 1, "f(t, q, u, loads)")                                             \
  X(forcing_jacobian, fk_forcing_fn,                                                                 \
    (double t, const double* q, const double* u, const double* loads, const double* c, double* J),   \
    (t, q, u, loads, c, out), n, 2 * n, "[df/dq | df/du]")                                           \
  X(mass_jacobian, fk_mass_jacobian_fn, (const double* q, const double* c, const double* a, double* D), \
    (q, c, a, out), n, n, "D[r + n k] = sum_s dM_rs/dq_k a_s")                                       \
  X(kinematics, fk_kinematics_fn, (const double* q, const double* u, double* qdot), (q, u, out), n, 1, \
    "qdot(q, u)")                                                                                    \
  X(kinematics_jacobian, fk_kinematics_jacobian_fn, (const double* q, const double* u, double* J),   \
    (q, u, out), n, 2 * n, "[dqdot/dq | dqdot/du]")                                                  \
  X(outputs, fk_outputs_fn, (const double* q, const double* u, const double* c, double* out),        \
    (q, u, c, out), FK_N_OUTPUTS, 1,                                                                 \
    "FK_OUTPUT_*: tip_lateral, tip_axial, momentum n1, n2, angular momentum, kinetic, strain energy")  \
  X(mass_forcing, fk_forcing_fn,                                                                     \
    (double t, const double* q, const double* u, const double* loads, const double* c, double* Mf),  \
    (t, q, u, loads, c, out), n, n + 1, "[M | f]: mass and forcing in one scope")                    \
  X(rigid_columns_forcing, fk_forcing_fn,                                                            \
    (double t, const double* q, const double* u, const double* loads, const double* c, double* Cf),  \
    (t, q, u, loads, c, out), n, 4, "[C | f]: mass_rigid_columns and forcing in one scope")          \
  X(jacobians, fk_jacobians_fn,                                                                      \
    (double t, const double* q, const double* u, const double* loads, const double* c, const double* a, \
     double* JDM),                                                                                   \
    (t, q, u, loads, c, a, out), n, 4 * n,                                                           \
    "[df/dq | df/du | D | M]: forcing_jacobian, mass_jacobian and mass in one scope")             \
  X(mass_sample, fk_mass_fn, (const double* q, const double* c, double* M), (q, c, out), n, n,       \
    "M(q) for the per-sample check (optional: null means mass)")                                 \
  X(mass_outputs, fk_outputs_fn, (const double* q, const double* u, const double* c, double* MO),    \
    (q, u, c, out), n * n + FK_N_OUTPUTS, 1,                                                         \
    "[M | outputs]: mass_sample, then outputs (optional: null means the two kernels)")

/* FK_KERNEL_constants, FK_KERNEL_mass, ...: a kernel's row number. */
#define FK_KERNEL_ENUMERATOR(name, type, params, args, rows, cols, description) FK_KERNEL_##name,
enum fk_kernel { FK_KERNEL_TABLE(FK_KERNEL_ENUMERATOR) FK_N_KERNELS };
#undef FK_KERNEL_ENUMERATOR

/* The shape of a kernel's output, for a set with n coordinates and n_constants constants. */
#define FK_KERNEL_SHAPE_CASE(name, type, params, args, rows, cols, description) \
  case FK_KERNEL_##name:                                                         \
    *out_rows = (rows);                                                          \
    *out_cols = (cols);                                                          \
    return;
static inline void fk_kernel_shape(int kernel, int n, int n_constants, int* out_rows, int* out_cols) {
  (void)n;
  (void)n_constants;
  switch (kernel) { FK_KERNEL_TABLE(FK_KERNEL_SHAPE_CASE) }
  *out_rows = 0;
  *out_cols = 0;
}
#undef FK_KERNEL_SHAPE_CASE

typedef struct fk_model_info {
  int abi_version;
  const char* generator_version;
  const char* model;   /* e.g. "present_2x3", the symbol prefix without fk_ */
  const char* variant; /* a variant's name as model_id.hpp spells it: "present", "present-sym", ... */
  const char* model_hash;
  int n_stretch;
  int n_bending;
  int n; /* generalized coordinates = generalized speeds */
  const char* const* coordinate_names;
  const char* const* speed_names;
  int n_loads;
  const char* const* load_names;
  int n_params;
  const fk_param_info* params;
  int n_constants;
  /* 1 when M's elastic columns do not depend on q (present, classical): M = M0 + [0 | C(q)]. */
  int mass_elastic_columns_constant;
  int mass_symmetric; /* 1 for present-sym */
  /* Per kernel of the table: the structurally nonzero entries of its output (mass_pattern, ...),
   * then the function (mass, ...). */
#define FK_KERNEL_PATTERN_MEMBER(name, type, params, args, rows, cols, description) fk_pattern name##_pattern;
  FK_KERNEL_TABLE(FK_KERNEL_PATTERN_MEMBER)
#undef FK_KERNEL_PATTERN_MEMBER
#define FK_KERNEL_FUNCTION_MEMBER(name, type, params, args, rows, cols, description) type name;
  FK_KERNEL_TABLE(FK_KERNEL_FUNCTION_MEMBER)
#undef FK_KERNEL_FUNCTION_MEMBER
} fk_model_info;

typedef const fk_model_info* (*fk_info_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* FLEXKANE_KERNEL_ABI_H */
