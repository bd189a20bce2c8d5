// One progress line on stderr, the same style for every command (simulate, stability, bench):
//   flexkane simulate: t = 3.20 / 15.00 s (21%), 12 345 steps, 4 100 steps/s, 11 s left
// On a terminal the line is rewritten in place (at most five times a second) once the work has
// taken longer than a delay, and cleared or ended when done. Off a terminal it is silent, or,
// when asked (batch logs), one line per tenth of the work.
#pragma once

#include <chrono>
#include <string>

namespace flexkane {

// Where a run is: what simulate_modal and fe::simulate report to a progress callback.
struct RunProgress {
  double t = 0, t_end = 0;  // s: reached, asked for
  long steps = 0;           // accepted steps so far
};

class ProgressLine {
 public:
  enum class Mode {
    off,
    terminal,           // only on a terminal
    terminal_or_tenths  // on a terminal; otherwise one line per tenth of the work
  };
  // prefix: "flexkane simulate"; delay_s: nothing is shown before this much wall time.
  ProgressLine(std::string prefix, Mode mode, double delay_s = 1.0);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // fraction of the work done (0..1); detail says where it is ("t = 3.20 / 15.00 s");
  // count and unit (when count >= 0) give the rate: "12 345 steps, 4 100 steps/s".
  void update(double fraction, const std::string& detail, long count = -1, const std::string& unit = "");
  // Whether an update at this fraction would show anything now: a caller that updates often (at
  // every sample of a run) makes its detail only then.
  bool due(double fraction) const;
  // A line of its own (a log line), printed above the progress line.
  void message(const std::string& line);
  // Ends the progress line (a newline after the last state shown, if any was).
  void finish();

  bool active() const { return mode_ != Mode::off; }
  static bool stderr_is_terminal();

 private:
  std::string text(double fraction, const std::string& detail, long count, const std::string& unit, double elapsed) const;
  void draw(const std::string& line);

  std::string prefix_;
  Mode mode_;
  bool terminal_;
  double delay_s_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool shown_ = false;
  int last_tenth_ = -1;
  std::size_t last_length_ = 0;
  std::string last_line_;
};

// "950 ms", "12 s", "3 min 04 s", "2 h 05 min" (the time-left part of a progress line).
std::string format_duration(double seconds);
// 12345 -> "12 345" (thin groups for counts).
std::string format_count(long value);

}  // namespace flexkane
