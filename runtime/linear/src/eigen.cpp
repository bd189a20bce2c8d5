// The eigen-analysis of a linear model's A (linear.hpp): modes, frequencies, damping ratios and
// mode shapes along the span.
#include <algorithm>
#include <cmath>

#include "flexkane/linear.hpp"
#include "flexkane/modes.hpp"
#include "mode_list.hpp"

namespace flexkane::linear {

std::vector<std::size_t> mode_candidates(const Eigen::VectorXcd& ev, double zero) {
  std::vector<std::size_t> keep;
  int zeros = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    const std::complex<double> l = ev[k];
    // One of each conjugate pair (Im > 0); of a real pair +-sigma (a conservative system's
    // divergence) the growing one; of the zero eigenvalues one of each pair (a coordinate and
    // its speed: a rigid motion's, or a mode at the spin where it is lost).
    if (std::abs(l) <= zero) {
      if (zeros++ % 2 == 0) keep.push_back(static_cast<std::size_t>(k));
    } else if (l.imag() > zero || (std::abs(l.imag()) <= zero && l.real() > zero)) {
      keep.push_back(static_cast<std::size_t>(k));
    }
  }
  return keep;
}

double sort_spectrum(const Eigen::VectorXcd& ev, LinearModel& lm) {
  double biggest = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) biggest = std::max(biggest, std::abs(ev[k]));
  std::vector<Eigen::Index> order(ev.size());
  for (Eigen::Index k = 0; k < ev.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(ev[a]) != std::abs(ev[b]) ? std::abs(ev[a]) < std::abs(ev[b])
                                              : ev[a].imag() > ev[b].imag();
  });
  lm.eigenvalues.resize(ev.size());
  for (Eigen::Index k = 0; k < ev.size(); ++k) lm.eigenvalues[k] = ev[order[k]];
  return 1e-7 * biggest + 1e-9;
}

void fill_mode(Mode& mode, std::complex<double> l, double zero) {
  mode.eigenvalue = std::complex<double>(l.real(), std::abs(l.imag()) <= zero ? 0.0 : l.imag());
  mode.oscillating = mode.eigenvalue.imag() > 0;
  mode.natural = std::abs(l);
  mode.frequency = mode.oscillating ? mode.eigenvalue.imag() : std::nan("");
  mode.damping_ratio = mode.natural > zero ? -l.real() / mode.natural : 0.0;
}

void normalize_shape(std::vector<std::complex<double>>& lat, std::vector<std::complex<double>>& ax,
                     Mode& mode) {
  std::complex<double> big = 0;
  for (const auto* v : {&lat, &ax})
    for (const auto& z : *v)
      if (std::abs(z) > std::abs(big)) big = z;
  const std::complex<double> scale =
      std::abs(big) > 0 ? std::conj(big) / (std::abs(big) * std::abs(big)) : 1.0;
  mode.lateral.clear();
  mode.axial.clear();
  for (const auto& z : lat) mode.lateral.push_back((z * scale).real());
  for (const auto& z : ax) mode.axial.push_back((z * scale).real());
}

void number_modes(std::vector<Mode>& modes) {
  std::stable_sort(modes.begin(), modes.end(),
                   [](const Mode& a, const Mode& b) { return a.natural < b.natural; });
  int elastic = 0, chord = 0, axial = 0, rigid = 0;
  for (Mode& m : modes) {
    if (m.kind == "rigid") {
      m.order = ++rigid;
      continue;
    }
    m.number = ++elastic;
    m.order = m.kind == "axial" ? ++axial : ++chord;
  }
}

void analyze(LinearModel& lm, const fk_model_info& info, const ModeFamily& family, double L, int stations) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(lm.A, true);
  const Eigen::VectorXcd ev = es.eigenvalues();
  const Eigen::MatrixXcd V = es.eigenvectors();
  const double zero = sort_spectrum(ev, lm);

  const int n = info.n, ms = info.n_stretch, mb = info.n_bending;
  lm.stations.clear();
  for (int i = 0; i < stations; ++i) lm.stations.push_back(L * i / (stations - 1));
  lm.modes.clear();
  for (const std::size_t k : mode_candidates(ev, zero)) {
    Mode mode;
    fill_mode(mode, ev[static_cast<Eigen::Index>(k)], zero);
    const Eigen::VectorXcd v = V.col(static_cast<Eigen::Index>(k));
    double e_axial = 0, e_chord = 0, e_rigid = 0;
    for (int i = 0; i < ms; ++i) e_axial += std::norm(v[i]);
    for (int i = 0; i < mb; ++i) e_chord += std::norm(v[ms + i]);
    if (!lm.prescribed) e_rigid = std::norm(v[n - 3]) + std::norm(v[n - 2]) + std::norm(L * v[n - 1]);
    const double elastic = e_axial + e_chord;
    // Under a prescribed motion every mode is elastic (a zero eigenvalue: a mode at its loss).
    const bool rigid = !lm.prescribed && (mode.natural <= zero || elastic < 1e-6 * e_rigid);
    mode.kind = rigid ? "rigid" : e_axial > e_chord ? "axial" : "chordwise";
    std::vector<std::complex<double>> lat(stations), ax(stations);
    for (int s = 0; s < stations; ++s) {
      for (int i = 0; i < ms; ++i) ax[s] += family.value(1, i + 1, 0, lm.stations[s], L) * v[i];
      for (int i = 0; i < mb; ++i) lat[s] += family.value(2, i + 1, 0, lm.stations[s], L) * v[ms + i];
    }
    normalize_shape(lat, ax, mode);
    lm.modes.push_back(std::move(mode));
  }
  number_modes(lm.modes);
}

}  // namespace flexkane::linear
