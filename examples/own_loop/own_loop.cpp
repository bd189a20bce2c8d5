// What "linking generated kernels" means: this program compiles a generated kernel set itself
// (it includes the emitted source) and integrates it with its own fixed-step loop. It uses only
// the flat C ABI (flexkane/kernel_abi.h) and the set's metadata (fk_model_info): no flexkane
// library, no GSL, no Eigen.
//
// The scene is Seo & Yoo's Problem 1, case 2 (scenes/problem1_case2.toml: a torque
// T = Tmax (1 - cos 2 pi t / t_f) at the left end, paper Eq. 68 as printed), with the paper's
// 2 stretch + 3 bending modes and the kernel set that carries only the torque term. It prints
// t (s) and the tip deflection u2(L) (m, frame A) every `every` s.
//
//   c++ -O2 -std=c++17 -I PREFIX/include -I PREFIX/share/flexkane/kernels/present_2x3_T \
//       own_loop.cpp -o own_loop && ./own_loop [t_end] [step] [every]
//
// What the program must supply, because a kernel set holds only the equations:
//  * the parameter vector p: the beam's properties and the modal integrals the set names in
//    fk_model_info::params (each integral's integrand is described there: products of mode
//    functions and their x-derivatives, a polynomial weight or a tail integral int_x^L);
//  * the mode functions (here the cantilever eigenfunctions the runtime uses by default);
//  * the load values in the order of fk_model_info::load_names;
//  * a solver for M(q) udot = f and a time stepper.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fk_present_2x3_T.cpp"  // the generated kernel set, compiled into this program

namespace {

const double kPi = 3.14159265358979323846;

// Problem 1 (Table 1): rho = 1.2 kg/m, E = 70 GPa, S = 4e-4 m^2, I = 2e-7 m^4, L = 10 m.
struct Beam {
  double rho = 1.2, EA = 70.0e9 * 4.0e-4, EI = 70.0e9 * 2.0e-7, L = 10.0;
  double dT = 0.0, dR = 0.0;  // torque and force locations, m from the left end
};
const double kTorqueMax = 150.0, kTorqueDuration = 10.0;  // Tmax (N m), t_f (s)

double torque(double t) {
  return (t > 0 && t < kTorqueDuration) ? kTorqueMax * (1 - std::cos(2 * kPi * t / kTorqueDuration)) : 0.0;
}

// Cantilever eigenfunctions, normalized to int_0^1 f^2 dxi = 1: axial sqrt(2) sin(k xi) with
// k = (2i - 1) pi / 2; bending cosh z - cos z - sigma (sinh z - sin z) with z = beta_i xi,
// 1 + cos(beta) cosh(beta) = 0. field 1 = stretch, 2 = bending; d-th x-derivative at x (m).
double bending_root(int mode) {
  double b = mode == 1 ? 1.875 : (2 * mode - 1) * kPi / 2;
  for (int it = 0; it < 100; ++it) {  // Newton on cos b + 1 / cosh b (the same roots)
    const double step = (std::cos(b) + 1 / std::cosh(b)) / (-std::sin(b) - std::tanh(b) / std::cosh(b));
    b -= step;
    if (std::fabs(step) < 1e-15 * b) break;
  }
  return b;
}

double mode_value(int field, int mode, int d, double x, double L) {
  const double xi = x / L;
  if (field == 1) {
    const double k = (2 * mode - 1) * kPi / 2;
    return std::sqrt(2.0) * std::pow(k / L, d) * std::sin(k * xi + d * kPi / 2);
  }
  const double b = bending_root(mode), z = b * xi;
  const double sigma = (std::cosh(b) + std::cos(b)) / (std::sinh(b) + std::sin(b));
  // d-th derivative of cosh z - sigma sinh z and of -cos z + sigma sin z (low modes only here,
  // so the cosh - sinh cancellation is harmless).
  const double hyper = (d % 2 == 0) ? std::cosh(z) - sigma * std::sinh(z) : std::sinh(z) - sigma * std::cosh(z);
  const double trig = -std::cos(z + d * kPi / 2) + sigma * std::sin(z + d * kPi / 2);
  return std::pow(b / L, d) * (hyper + trig);
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(n), w(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        const double step = p1 / dp;
        z -= step;
        if (std::fabs(step) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2 / ((1 - z * z) * dp * dp);
    }
  }
};

double location(int where, const Beam& beam) {
  switch (where) {
    case FK_LOCATION_L: return beam.L;
    case FK_LOCATION_TORQUE: return beam.dT;
    case FK_LOCATION_FORCE: return beam.dR;
    default: return 0;
  }
}

double factors(const fk_spatial_factor* f, int n, double x, double L) {
  double v = 1;
  for (int k = 0; k < n; ++k) v *= mode_value(f[k].field, f[k].mode, f[k].derivative, x, L);
  return v;
}

// The value of one parameter of the set, from its description in the metadata.
double parameter(const fk_param_info& p, const Beam& beam, const GaussLegendre& rule) {
  if (p.kind == FK_PARAM_PROPERTY) {
    const char* n = p.name;
    if (!std::strcmp(n, "rho")) return beam.rho;
    if (!std::strcmp(n, "EA")) return beam.EA;
    if (!std::strcmp(n, "EI")) return beam.EI;
    if (!std::strcmp(n, "L")) return beam.L;
    if (!std::strcmp(n, "dT")) return beam.dT;
    if (!std::strcmp(n, "dR")) return beam.dR;
    std::fprintf(stderr, "own_loop: unknown property %s\n", n);
    std::exit(2);
  }
  if (p.kind == FK_PARAM_POINT_VALUE) return factors(p.factors, 1, location(p.location, beam), beam.L);
  // FK_PARAM_INTEGRAL: int_0^upper w(x) prod factors(x) dx, w a polynomial or a tail integral.
  const double upper = location(p.location, beam);
  double sum = 0;
  for (std::size_t i = 0; i < rule.x.size(); ++i) {
    const double x = 0.5 * upper * (rule.x[i] + 1), wx = 0.5 * upper * rule.w[i];
    double weight = p.n_weight_terms == 0 ? 1.0 : 0.0;
    for (int k = 0; k < p.n_weight_terms; ++k)
      weight += p.weight[k].coefficient * std::pow(beam.L, p.weight[k].power_of_L) * std::pow(x, p.weight[k].power_of_x);
    if (p.n_tail_factors > 0) {  // int_x^L xi^power prod tail_factors(xi) dxi
      weight = 0;
      for (std::size_t j = 0; j < rule.x.size(); ++j) {
        const double xi = x + 0.5 * (beam.L - x) * (rule.x[j] + 1), wxi = 0.5 * (beam.L - x) * rule.w[j];
        weight += wxi * std::pow(xi, p.tail_power_of_x) * factors(p.tail_factors, p.n_tail_factors, xi, beam.L);
      }
    }
    sum += wx * weight * factors(p.factors, p.n_factors, x, beam.L);
  }
  return sum;
}

// Solves A x = b in place (A n x n column-major, overwritten) by Gaussian elimination with
// partial pivoting; returns false when A is singular to working precision.
bool solve(std::vector<double>& A, std::vector<double>& b, int n) {
  for (int k = 0; k < n; ++k) {
    int piv = k;
    for (int i = k + 1; i < n; ++i)
      if (std::fabs(A[k * n + i]) > std::fabs(A[k * n + piv])) piv = i;
    if (A[k * n + piv] == 0) return false;
    if (piv != k) {
      for (int j = 0; j < n; ++j) std::swap(A[j * n + k], A[j * n + piv]);
      std::swap(b[k], b[piv]);
    }
    for (int i = k + 1; i < n; ++i) {
      const double m = A[k * n + i] / A[k * n + k];
      for (int j = k; j < n; ++j) A[j * n + i] -= m * A[j * n + k];
      b[i] -= m * b[k];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    for (int j = i + 1; j < n; ++j) b[i] -= A[j * n + i] * b[j];
    b[i] /= A[i * n + i];
  }
  return true;
}

// The equations of motion as a first-order system y' = g(t, y), y = [q, u].
struct System {
  const fk_model_info& info;
  std::vector<double> c, M, f, loads;
  bool rhs(double t, const double* y, double* dy) {
    const int n = info.n;
    for (int i = 0; i < info.n_loads; ++i) loads[i] = !std::strcmp(info.load_names[i], "T") ? torque(t) : 0.0;
    // Every kernel returns FK_OK, or a status saying why its output has no value.
    if (info.kinematics(y, y + n, dy) != FK_OK) return false;  // qdot
    // M and f are written only on their patterns; the rest stays as zero-filled once.
    if (info.mass(y, c.data(), M.data()) != FK_OK) return false;
    if (info.forcing(t, y, y + n, loads.data(), c.data(), f.data()) != FK_OK) return false;
    std::vector<double> A = M, b = f;
    if (!solve(A, b, n)) return false;
    for (int i = 0; i < n; ++i) dy[n + i] = b[i];  // udot
    return true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const double t_end = argc > 1 ? std::atof(argv[1]) : 15.0;  // s
  const double h = argc > 2 ? std::atof(argv[2]) : 2.0e-4;    // s: RK4 step, below 2.8 / 2280 rad/s
  const double every = argc > 3 ? std::atof(argv[3]) : 0.5;   // s between printed samples
  if (!(t_end > 0) || !(h > 0) || !(every >= h)) {
    std::fprintf(stderr, "usage: own_loop [t_end > 0] [step > 0] [every >= step]\n");
    return 2;
  }
  const fk_model_info& info = *fk_present_2x3_T_info();
  if (info.abi_version != FK_ABI_VERSION) {
    std::fprintf(stderr, "own_loop: kernel ABI %d, header %d\n", info.abi_version, FK_ABI_VERSION);
    return 2;
  }
  const int n = info.n;

  // Parameters from the metadata, then the set's constants, once.
  const Beam beam;
  const GaussLegendre rule(64);
  std::vector<double> p(info.n_params);
  for (int i = 0; i < info.n_params; ++i) p[i] = parameter(info.params[i], beam, rule);
  System sys{info, std::vector<double>(info.n_constants), std::vector<double>(n * n, 0.0), std::vector<double>(n, 0.0),
             std::vector<double>(info.n_loads, 0.0)};
  if (info.constants(p.data(), sys.c.data()) != FK_OK) {
    std::fprintf(stderr, "own_loop: the constants kernel failed for these parameters\n");
    return 1;
  }

  // At rest, undeformed, theta = 0 (the scene's [initial]); classical RK4.
  std::vector<double> y(2 * n, 0.0), k1(2 * n), k2(2 * n), k3(2 * n), k4(2 * n), tmp(2 * n);
  std::vector<double> out(FK_N_OUTPUTS, 0.0);
  const long steps = std::lround(t_end / h), per_sample = std::lround(every / h);
  std::printf("# %s: t (s), tip_lateral u2(L) (m, frame A); fixed-step RK4, h = %g s\n", info.model, h);
  for (long s = 0; s <= steps; ++s) {
    const double t = s * h;
    if (s % per_sample == 0) {
      if (info.outputs(y.data(), y.data() + n, sys.c.data(), out.data()) != FK_OK) {
        std::fprintf(stderr, "own_loop: the outputs kernel failed at t = %g s\n", t);
        return 1;
      }
      std::printf("%.6f %.9f\n", t, out[FK_OUTPUT_TIP_LATERAL]);
    }
    if (s == steps) break;
    auto stage = [&](const std::vector<double>& k, double a, std::vector<double>& into, double ts) {
      for (int i = 0; i < 2 * n; ++i) tmp[i] = y[i] + a * h * k[i];
      return sys.rhs(ts, tmp.data(), into.data());
    };
    bool ok = sys.rhs(t, y.data(), k1.data());
    ok = ok && stage(k1, 0.5, k2, t + h / 2) && stage(k2, 0.5, k3, t + h / 2) && stage(k3, 1.0, k4, t + h);
    if (!ok) {
      std::fprintf(stderr, "own_loop: a kernel failed or the mass matrix is singular at t = %g s\n", t);
      return 1;
    }
    for (int i = 0; i < 2 * n; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    for (int i = 0; i < 2 * n; ++i)
      if (!std::isfinite(y[i])) {
        std::fprintf(stderr, "own_loop: the state is not finite at t = %g s\n", t + h);
        return 1;
      }
  }
  return 0;
}
