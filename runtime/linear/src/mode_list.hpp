// Building the mode list of a spectrum (eigen.cpp), shared by the modal and the FE analyses.
#pragma once

#include <complex>
#include <vector>

#include "flexkane/linear.hpp"

namespace flexkane::linear {

// The eigenvalues that stand for a mode: one of each conjugate pair, the growing one of a real
// pair, every zero one (|lambda| <= zero).
std::vector<std::size_t> mode_candidates(const Eigen::VectorXcd& ev, double zero);
// The spectrum ev into lm.eigenvalues, by |lambda| (ties: the positive imaginary part first).
// Returns the magnitude at or below which an eigenvalue is zero: a defective zero eigenvalue (a
// free beam's rigid motions) splits by ~sqrt(eps) of the spectrum's scale, so 1e-7 of the largest.
double sort_spectrum(const Eigen::VectorXcd& ev, LinearModel& lm);
// Eigenvalue, frequency, natural frequency and damping ratio of a mode.
void fill_mode(Mode& mode, std::complex<double> lambda, double zero);
// Real shapes from complex ones: rotated so that the largest value is real, scaled to 1.
void normalize_shape(std::vector<std::complex<double>>& lateral, std::vector<std::complex<double>>& axial,
                     Mode& mode);
// Sorts by |lambda| and numbers the modes (number among the elastic ones, order within the kind).
void number_modes(std::vector<Mode>& modes);

}  // namespace flexkane::linear
