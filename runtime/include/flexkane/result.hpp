// What a run produces, for every method (modal or FE): the sampled history and a summary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace flexkane {

// The contract columns of history.csv (docs/spec.md "Command line and files"):
//   t (s), x_left, y_left (m, left end O in N), theta (rad, continuous),
//   tip_lateral (m, u2(L) in frame A), tip_axial (m, u1(L) in frame A); then extras.
inline const std::vector<std::string>& contract_columns() {
  static const std::vector<std::string> c{"t", "x_left", "y_left", "theta", "tip_lateral", "tip_axial"};
  return c;
}

struct History {
  std::vector<std::string> columns = contract_columns();
  std::vector<std::vector<double>> rows;  // one per sample, columns.size() values each
  void add(std::vector<double> row) { rows.push_back(std::move(row)); }
  // Index of a column by name; throws PreconditionError when absent (the caller's bug).
  std::size_t column(const std::string& name) const;
};

// One sample of a run, by name: what every method says about its state at time t. SI units;
// positions and momenta in frame N, the tip in the left-end frame A.
struct Sample {
  double t = 0;                                  // s
  double x_left = 0, y_left = 0;                 // m, the left end O in N
  double theta = 0;                              // rad, angle from n1 to a1, continuous
  double tip_lateral = 0, tip_axial = 0;         // m, u2(L) and u1(L) in A
  double omega = 0;                              // rad/s, angular velocity of A
  double momentum_n1 = 0, momentum_n2 = 0;       // kg m/s, linear momentum in N
  double angular_momentum = 0;                   // kg m^2/s, about O* along n3
  double kinetic_energy = 0, strain_energy = 0;  // J
  // Recorded only by the methods that have them (SampleColumns):
  double x_cm = 0, y_cm = 0;                  // m, centre of mass in N (FE)
  double mass_det_ratio = 0, mass_rcond = 0;  // det M(q)/det M(0), rcond of M(q) (modal)
  double mass_min_singular_value = 0;         // smallest singular value of M(q) (modal)
  // A prescribed motion's drive (motion.hpp): torque about the axis and on the root cross
  // section (N m), the hub's force on the beam at O in frame A (N), the work done so far (J).
  double drive_torque = 0, drive_torque_root = 0, drive_force_a1 = 0, drive_force_a2 = 0, drive_work = 0;
};

// The optional column groups of a history.
struct SampleColumns {
  bool centre_of_mass = false;       // x_cm, y_cm
  bool mass_health = false;          // mass_det_ratio, mass_rcond
  bool mass_singular_value = false;  // mass_min_singular_value
  bool drive = false;                // drive_torque, drive_force_a1, drive_force_a2, drive_torque_root, drive_work
};

// One column vocabulary for every method: the contract columns, then omega, momentum_n1,
// momentum_n2, angular_momentum, kinetic_energy, strain_energy, energy (kinetic + strain), then
// the optional groups in the order of SampleColumns.
class Recorder {
 public:
  // Sets history's columns; history must outlive the recorder. expected_samples (the run's
  // SampleTimes::count(), 0: unknown) reserves the rows.
  Recorder(History& history, SampleColumns columns, long expected_samples = 0);
  void record(const Sample& sample);
  // The time of the latest sample (s); -infinity before the first.
  double last_time() const;

 private:
  History& history_;
  SampleColumns columns_;
};

struct RunResult {
  History history;
  bool ok = false;
  std::string failure;   // the FailureKind's name (ode_system.hpp): "singular_mass", "step_floor",
                         // "not_finite", "step_budget", "newton" ...; empty when ok
  std::string reason;    // a sentence saying why and when
  double t_reached = 0;  // s
  long steps = 0;
  long rhs_evals = 0;
  double wall_s = 0;
  double cpu_s = 0;
  std::string method;
  int signal = 0;        // the stop request's signal when failure is "interrupted" (summary's "signal")
  nlohmann::json extra = nlohmann::json::object();  // method specifics (modes, elements, ...)
  // The model choice's records ("mode_selection", "method_selection"; run_chosen in run.hpp).
  nlohmann::json choice = nlohmann::json::object();
  // Full states per history row, when asked for (modal: y = [q, u] in the ABI's order).
  std::vector<std::vector<double>> states;

  // summary.json, assembled here for every method and front: the method's specifics (extra),
  // the model choice's records, then the run's outcome, counts and times.
  nlohmann::json summary() const;
};

// How far two runs sampled on the same grid (the same interval from t = 0) are apart, over their
// common samples: the tip deflection (max and RMS of the difference, m) and the left ends (max
// distance, m).
struct RunDifference {
  double tip_max = 0, tip_rms = 0, trajectory_max = 0;
  std::size_t samples = 0;
};
RunDifference compare_runs(const RunResult& a, const RunResult& b);
// The larger of compare_runs' largest tip and left-end path differences (m).
double largest_difference(const RunResult& a, const RunResult& b);
// Whether the run ended on a stop request (its failure is FailureKind::interrupted).
bool was_interrupted(const RunResult& r);
// The largest distance in N between the two runs' tips, sample by sample: the tip at
// O + (L + u1(L)) a1 + u2(L) a2 from the history's columns, for a beam of length L (a measure of a
// large deflection that does not hang on the root section's angle).
double max_tip_distance(const RunResult& a, const RunResult& b, double L);

// Writes DIR/history.csv and DIR/summary.json, each whole or not at all (write, then rename).
// Throws EnvironmentError naming the path on an I/O failure.
void write_run(const std::string& dir, const RunResult& result);

// The output directory a command will write, checked before any work: an existing directory we
// can write into, or a path whose nearest existing ancestor is one (probed with a temporary file
// that is removed again). A directory written through StagedDirectory (`staged`: every output
// directory but generate's) is first written as a sibling: its parent is probed for that too.
// Nothing is created. Throws InputError naming `origin` (the flag, the Python keyword).
void check_output_dir(const std::string& origin, const std::string& dir, bool staged = true);

// Creates dir and its parents unless they exist; EnvironmentError naming it when it cannot.
void create_output_dir(const std::string& dir);

// CPU time consumed by the calling thread, s (CLOCK_THREAD_CPUTIME_ID). Every run's cpu_s, modal or
// FE, comes from this one clock, so that runs timed on several threads at once, or beside other
// work in the same process, are timed alike (std::clock() counts the whole process).
double thread_cpu_seconds();

// Writes text to path atomically (temporary file in the same directory, then rename);
// EnvironmentError naming the path when it cannot.
void write_file_atomic(const std::string& path, const std::string& text);
// Writes text to path in place and fsyncs it, for a file inside a private directory that is put
// in place whole afterwards (a kernel cache build); EnvironmentError naming the path.
void write_file_synced(const std::string& path, const std::string& text);

}  // namespace flexkane
