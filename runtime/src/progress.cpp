#include "flexkane/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace flexkane {

std::string format_duration(double s) {
  char b[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 1) std::snprintf(b, sizeof b, "%.0f ms", 1000 * s);
  else if (s < 60) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%.0f min %02.0f s", std::floor(s / 60), std::fmod(std::floor(s), 60.0));
  else std::snprintf(b, sizeof b, "%.0f h %02.0f min", std::floor(s / 3600), std::floor(std::fmod(s, 3600.0) / 60));
  return b;
}

std::string format_count(long v) {
  std::string digits = std::to_string(v < 0 ? -v : v), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ' ';
    out += digits[i];
  }
  return v < 0 ? "-" + out : out;
}

bool ProgressLine::stderr_is_terminal() { return ::isatty(2) == 1; }

ProgressLine::ProgressLine(std::string prefix, Mode mode, double delay_s)
    : prefix_(std::move(prefix)), mode_(mode), terminal_(stderr_is_terminal()), delay_s_(delay_s),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  if (mode_ == Mode::terminal && !terminal_) mode_ = Mode::off;
}

ProgressLine::~ProgressLine() { finish(); }

std::string ProgressLine::text(double f, const std::string& detail, long count, const std::string& unit, double elapsed) const {
  char pct[16];
  std::snprintf(pct, sizeof pct, "%.0f%%", 100 * std::min(1.0, std::max(0.0, f)));
  std::string t = prefix_ + ": " + detail + " (" + pct + ")";
  if (count >= 0) {
    t += ", " + format_count(count) + " " + unit;
    if (elapsed > 0) t += ", " + format_count(std::lround(static_cast<double>(count) / elapsed)) + " " + unit + "/s";
  }
  if (f > 0 && f < 1) t += ", " + format_duration(elapsed * (1 - f) / f) + " left";
  else if (f >= 1) t += ", " + format_duration(elapsed);
  return t;
}

void ProgressLine::draw(const std::string& line) {
  std::string padded = line;
  if (padded.size() < last_length_) padded.append(last_length_ - padded.size(), ' ');
  std::fprintf(stderr, "\r%s", padded.c_str());
  std::fflush(stderr);
  last_length_ = line.size();
  shown_ = true;
}

bool ProgressLine::due(double fraction) const {
  if (mode_ == Mode::off) return false;
  if (!terminal_)
    return static_cast<int>(std::floor(10 * std::min(1.0, std::max(0.0, fraction)))) > last_tenth_;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - start_).count() < delay_s_) return false;
  return !shown_ || fraction >= 1 || std::chrono::duration<double>(now - last_draw_).count() >= 0.2;
}

void ProgressLine::update(double fraction, const std::string& detail, long count, const std::string& unit) {
  if (mode_ == Mode::off) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (terminal_) {
    // The line is made only when it is drawn (a run updates at every sample).
    if (elapsed < delay_s_) return;
    if (shown_ && fraction < 1 && std::chrono::duration<double>(now - last_draw_).count() < 0.2) return;
    last_draw_ = now;
    last_line_ = text(fraction, detail, count, unit, elapsed);
    draw(last_line_);
  } else {
    const int tenth = static_cast<int>(std::floor(10 * std::min(1.0, std::max(0.0, fraction))));
    if (tenth <= last_tenth_) return;
    last_tenth_ = tenth;
    std::fprintf(stderr, "%s\n", text(fraction, detail, count, unit, elapsed).c_str());
    std::fflush(stderr);
  }
}

void ProgressLine::message(const std::string& line) {
  if (mode_ != Mode::off && terminal_ && shown_) {
    std::string blank(last_length_, ' ');
    std::fprintf(stderr, "\r%s\r%s\n", blank.c_str(), line.c_str());
    last_length_ = 0;
    draw(last_line_);
    return;
  }
  std::fprintf(stderr, "%s\n", line.c_str());
}

void ProgressLine::finish() {
  if (mode_ != Mode::off && terminal_ && shown_) {
    draw(last_line_);  // the final state, then the line is done
    std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
  shown_ = false;
  mode_ = Mode::off;
}

}  // namespace flexkane
