// `flexkane plot` and `simulate --plot` (issue 18; docs in README "Pictures of a run"): every
// shipped scene draws its charts and its animation without gnuplot errors, with the expected
// files and frame counts, modal and FE alike; --compare overlays and differences; without
// gnuplot the data and scripts are written with a one-line notice; bad arguments exit 2 with a
// message naming the file, line or flag, and write nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_process.hpp"
#include "flexkane/plot.hpp"
#include "flexkane/scene_io.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kExe = FLEXKANE_EXE;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("flexkane-test-plot-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

// Runs flexkane with argv (no shell); stderr into *err; env entries replace the inherited ones.
int run(const std::vector<std::string>& args, std::string* err = nullptr, const std::vector<std::string>& env = {}) {
  return flexkane::test::run_process(kExe, args, err, scratch("stderr.txt"), env);
}

std::string read(const fs::path& p) { return flexkane::test::read_text(p); }

std::size_t lines_of(const fs::path& p) {
  std::ifstream f(p);
  std::size_t n = 0;
  for (std::string l; std::getline(f, l);) ++n;
  return n;
}

// Frames of a GIF, by walking its blocks (GIF89a: header, logical screen descriptor and global
// colour table, then extensions and image descriptors until the trailer). -1 if damaged.
int gif_frames(const std::string& d) {
  if (d.size() < 13 || d.compare(0, 6, "GIF89a") != 0) return -1;
  std::size_t p = 13;
  const auto flags = static_cast<unsigned char>(d[10]);
  if (flags & 0x80) p += 3u << ((flags & 7) + 1);
  auto skip_sub_blocks = [&]() {
    while (p < d.size() && d[p] != 0) p += 1 + static_cast<unsigned char>(d[p]);
    ++p;
  };
  int frames = 0;
  while (p < d.size()) {
    const auto tag = static_cast<unsigned char>(d[p]);
    if (tag == 0x3B) return frames;  // trailer
    if (tag == 0x21) {               // extension: label, sub-blocks
      p += 2;
      skip_sub_blocks();
    } else if (tag == 0x2C) {  // image descriptor, local colour table, LZW code size, data
      if (p + 10 > d.size()) return -1;
      const auto f = static_cast<unsigned char>(d[p + 9]);
      p += 10;
      if (f & 0x80) p += 3u << ((f & 7) + 1);
      ++p;
      skip_sub_blocks();
      ++frames;
    } else {
      return -1;
    }
  }
  return -1;
}

const char* kCharts[] = {"tip", "path", "rotation", "energy", "momentum"};

void expect_chart(const fs::path& dir, const std::string& base) {
  for (const char* ext : {".png", ".svg", ".gp", ".csv"}) {
    const fs::path f = dir / (base + ext);
    EXPECT_TRUE(fs::exists(f) && fs::file_size(f) > 100) << f;
  }
}

// A CSV file as its header's names and its rows of numbers.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table read_table(const fs::path& p) {
  Table t;
  std::ifstream f(p);
  std::string line, cell;
  std::getline(f, line);
  for (std::stringstream ss(line); std::getline(ss, cell, ',');) t.names.push_back(cell);
  while (std::getline(f, line)) {
    std::vector<double> row;
    for (std::stringstream ss(line); std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    t.rows.push_back(row);
  }
  return t;
}

// shape.csv (the deformed beam from the model's own kinematics, or the FE's nodes) against the
// run's own outputs in history.csv: station 0 is the left end O, and the last station seen from
// frame A (N rotated by theta) is (L + u1(L), u2(L)) = (L + tip_axial, tip_lateral) (docs/spec.md,
// the history's columns). The modal shape's foreshortening is a trapezoid sum over the 21
// stations where the kernel's tip is an exact modal integral: measured at most 3.2e-7 m apart
// over Problem 2's 15 s (lateral 5.6e-8 m, the CSVs' ten digits); a shape without the
// foreshortening, in the wrong frame or from other mode functions is off by far more.
void expect_shape_matches_history(const fs::path& run_dir) {
  const Table history = read_table(run_dir / "history.csv"), shape = read_table(run_dir / "shape.csv");
  const std::size_t ht = history.column("t"), hx = history.column("x_left"), hy = history.column("y_left"),
                    hth = history.column("theta"), hlat = history.column("tip_lateral"), hax = history.column("tip_axial");
  const std::size_t st = shape.column("t"), ss = shape.column("s"), sx = shape.column("x"), sy = shape.column("y");
  const std::size_t stations = 21;
  ASSERT_EQ(shape.rows.size(), history.rows.size() * stations) << run_dir;
  const double L = shape.rows[stations - 1][ss];
  double worst_left = 0, worst_lateral = 0, worst_axial = 0, largest_axial = 0;
  for (std::size_t i = 0; i < history.rows.size(); ++i) {
    const auto &h = history.rows[i], &o = shape.rows[i * stations], &tip = shape.rows[i * stations + stations - 1];
    ASSERT_EQ(o[st], h[ht]);
    ASSERT_EQ(o[ss], 0.0);
    worst_left = std::max(worst_left, std::hypot(o[sx] - h[hx], o[sy] - h[hy]));
    const double c = std::cos(h[hth]), s = std::sin(h[hth]), dx = tip[sx] - h[hx], dy = tip[sy] - h[hy];
    worst_axial = std::max(worst_axial, std::abs(c * dx + s * dy - L - h[hax]));
    worst_lateral = std::max(worst_lateral, std::abs(-s * dx + c * dy - h[hlat]));
    largest_axial = std::max(largest_axial, std::abs(h[hax]));
  }
  EXPECT_LT(worst_left, 1e-7) << run_dir;
  EXPECT_LT(worst_lateral, 1e-6) << run_dir;
  EXPECT_LT(worst_axial, 1e-6) << run_dir << " (largest |u1(L)| " << largest_axial << " m)";
}

TEST(Plot, FrameSamplesAreEvenAndBounded) {
  using flexkane::plot::frame_samples;
  EXPECT_EQ(frame_samples(5, 120), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(frame_samples(101, 5), (std::vector<std::size_t>{0, 25, 50, 75, 100}));
  EXPECT_EQ(frame_samples(1, 10), (std::vector<std::size_t>{0}));
  EXPECT_EQ(frame_samples(1501, 120).size(), 120u);
  EXPECT_EQ(frame_samples(1501, 120).back(), 1500u);
}

// Every shipped scene, 0.4 s of it (41 samples; kept short: gnuplot draws every frame), its
// own method: charts, mass health, the animation with one frame per sample, each frame titled
// with its time and the loads, and the left end's trail; gnuplot neither fails nor warns.
TEST(Plot, EveryShippedSceneDrawsItsChartsAndAnimation) {
  int scenes = 0;
  for (const auto& e : fs::directory_iterator(std::string(FLEXKANE_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".toml") continue;
    ++scenes;
    const fs::path out = scratch(e.path().stem().string());
    std::string err;
    ASSERT_EQ(run({"simulate", e.path().string(), "--t-end", "0.4", "--plot", "--quiet", "--out", out.string()}, &err), 0) << err;
    EXPECT_EQ(err.find("gnuplot failed"), std::string::npos) << err;
    EXPECT_EQ(err.find("gnuplot warned"), std::string::npos) << err;
    const std::size_t samples = lines_of(out / "history.csv") - 1;
    // 0.4 s at the scene's own output interval (41 samples at the paper scenes' 0.01 s).
    const double interval = flexkane::load_scene(e.path().string()).output.interval;
    EXPECT_EQ(samples, static_cast<std::size_t>(std::lround(0.4 / interval)) + 1) << e.path();
    EXPECT_EQ(lines_of(out / "shape.csv") - 1, samples * 21) << "21 stations at every sample";
    EXPECT_EQ(lines_of(out / "loads.csv") - 1, samples);
    expect_shape_matches_history(out);
    for (const char* c : kCharts) expect_chart(out / "plots", c);
    if (read(out / "summary.json").find("\"method\": \"fe\"") == std::string::npos) expect_chart(out / "plots", "mass");
    EXPECT_EQ(gif_frames(read(out / "plots" / "animation.gif")), static_cast<int>(samples)) << e.path();
    EXPECT_TRUE(fs::exists(out / "plots" / "animation_strip.png"));
    EXPECT_EQ(lines_of(out / "plots" / "animation_trail.csv") - 1, samples) << "the left end at every frame";
    // Each frame's title: its time, and every load of loads.csv by name.
    const std::string script = read(out / "plots" / "animation.gp");
    std::size_t titles = 0;
    for (std::size_t p = script.find("set title \"t = "); p != std::string::npos; p = script.find("set title \"t = ", p + 1)) ++titles;
    EXPECT_EQ(titles, samples) << e.path();
    EXPECT_NE(script.find("set title \"t = 0.40 s"), std::string::npos) << "the last frame is at the end time";
    const std::string loads = read(out / "loads.csv");
    std::stringstream header(loads.substr(0, loads.find('\n')));
    std::string name;
    std::getline(header, name, ',');  // t
    while (std::getline(header, name, ',')) EXPECT_NE(script.find(name + " = "), std::string::npos) << name << " on the frames";
  }
  EXPECT_GE(scenes, 4);
}

// The warnings check above can fail: a run whose tip never moves gives gnuplot an empty y range,
// which it draws anyway with a warning; the warning is reported as a notice.
TEST(Plot, GnuplotWarningsAreReported) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path run_dir = scratch("still_run"), out = scratch("still_plots");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.05", "--quiet", "--out", run_dir.string()}), 0);
  // Every row the first row, at increasing times: every quantity constant.
  const std::string history = read(run_dir / "history.csv");
  const std::size_t h = history.find('\n'), r1 = history.find('\n', h + 1);
  const std::string first = history.substr(h + 1, r1 - h - 1), rest = first.substr(first.find(','));
  std::string still = history.substr(0, h + 1);
  for (int i = 0; i < 20; ++i) still += std::to_string(0.01 * i) + rest + "\n";
  std::ofstream(run_dir / "history.csv", std::ios::trunc) << still;
  std::string err;
  ASSERT_EQ(run({"plot", run_dir.string(), "--out", out.string(), "--no-animation"}, &err), 0) << err;
  EXPECT_NE(err.find("gnuplot warned while drawing " + (out / "tip").string() + ": "), std::string::npos) << err;
  EXPECT_NE(err.find("empty y range"), std::string::npos) << err;
  expect_chart(out, "tip");  // drawn all the same
}

// An FE run and a modal run of Problem 2 overlaid, with their differences; the frame bound.
TEST(Plot, CompareOverlaysRunsAndDrawsDifferences) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem2.toml";
  const fs::path modal = scratch("p2_present"), fe = scratch("p2_fe"), out = scratch("p2_compare");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "2", "--shape", "--quiet", "--out", modal.string()}), 0);
  ASSERT_EQ(run({"simulate", scene, "--t-end", "2", "--method", "fe", "--shape", "--quiet", "--out", fe.string()}), 0);
  expect_shape_matches_history(modal);  // 2 s of Problem 2: the tip deflects by metres
  expect_shape_matches_history(fe);
  {  // The FE run drawn on its own: its charts (no mass health, a notice says why) and animation.
    const fs::path fe_plots = scratch("p2_fe_plots");
    std::string fe_err;
    ASSERT_EQ(run({"plot", fe.string(), "--out", fe_plots.string(), "--frames", "10"}, &fe_err), 0) << fe_err;
    for (const char* c : kCharts) expect_chart(fe_plots, c);
    EXPECT_FALSE(fs::exists(fe_plots / "mass.png"));
    EXPECT_NE(fe_err.find("the FE's mass matrix is constant"), std::string::npos) << fe_err;
    EXPECT_EQ(fe_err.find("gnuplot warned"), std::string::npos) << fe_err;
    EXPECT_EQ(gif_frames(read(fe_plots / "animation.gif")), 10);
  }
  std::string err;
  ASSERT_EQ(run({"plot", modal.string(), "--compare", fe.string(), "--out", out.string(), "--frames", "25", "--fps", "10"}, &err), 0)
      << err;
  for (const char* c : kCharts) expect_chart(out, c);
  expect_chart(out, "compare_tip");
  expect_chart(out, "compare_path");
  // Both runs in the overlay's data, the FE's missing mass health said in a notice.
  EXPECT_EQ(read(out / "tip.csv").substr(0, read(out / "tip.csv").find('\n')), "t_1,tip_lateral_1,tip_axial_1,t_2,tip_lateral_2,tip_axial_2");
  EXPECT_NE(err.find("fe 40 el."), std::string::npos) << err;
  // A chart is titled by the runs it draws (issue 28: mass.png said "vs fe 40 el." without an FE
  // curve), and with two y-axes each series says which one it is read on.
  const std::string mass = read(out / "mass.gp"), tip_script = read(out / "tip.gp");
  EXPECT_EQ(mass.find("fe 40 el."), std::string::npos) << mass;
  EXPECT_NE(tip_script.find("fe 40 el."), std::string::npos) << tip_script;
  EXPECT_NE(tip_script.find("u2(L) (left axis)"), std::string::npos) << tip_script;
  EXPECT_NE(tip_script.find("u1(L) (right axis)"), std::string::npos) << tip_script;
  EXPECT_EQ(gif_frames(read(out / "animation.gif")), 25);
  EXPECT_NE(read(out / "animation.gp").find("delay 10 "), std::string::npos) << "10 frames/s is a delay of 10/100 s";
  // The differences are the histories' own: both runs sample the same times, so compare_tip is
  // the FE's u2(L) minus the present method's, and compare_path the distance of their left ends,
  // sample by sample (to the CSVs' ten digits). Present and FE part by millimetres to decimetres.
  const Table a = read_table(modal / "history.csv"), b = read_table(fe / "history.csv");
  const Table tip = read_table(out / "compare_tip.csv"), path = read_table(out / "compare_path.csv");
  ASSERT_EQ(tip.rows.size(), a.rows.size());
  ASSERT_EQ(b.rows.size(), a.rows.size());
  ASSERT_EQ(path.rows.size(), a.rows.size());
  const std::size_t t = a.column("t"), lat = a.column("tip_lateral"), x = a.column("x_left"),
                    y = a.column("y_left");
  const std::size_t tip_t = tip.column("t"), tip_d = tip.column("run_2"), path_d = path.column("run_2");
  double largest = 0;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(tip.rows[i][tip_t], a.rows[i][t]);
    EXPECT_NEAR(tip.rows[i][tip_d], b.rows[i][lat] - a.rows[i][lat], 1e-8) << "t = " << a.rows[i][t];
    EXPECT_NEAR(path.rows[i][path_d], std::hypot(b.rows[i][x] - a.rows[i][x], b.rows[i][y] - a.rows[i][y]),
                1e-8)
        << "t = " << a.rows[i][t];
    largest = std::max(largest, std::abs(tip.rows[i][tip_d]));
  }
  EXPECT_GT(largest, 1e-4);
  EXPECT_LT(largest, 1.0);
}

TEST(Plot, WithoutGnuplotTheDataAndScriptsAreWrittenWithOneNotice) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path run_dir = scratch("no_gnuplot_run"), out = scratch("no_gnuplot_plots"), empty = scratch("empty_path");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.5", "--shape", "--quiet", "--out", run_dir.string()}), 0);
  fs::create_directories(empty);
  std::string err;
  ASSERT_EQ(run({"plot", run_dir.string(), "--out", out.string(), "--quiet"}, &err, {"PATH=" + empty.string()}), 0) << err;
  for (const char* c : kCharts) {
    EXPECT_TRUE(fs::exists(out / (std::string(c) + ".csv"))) << c;
    EXPECT_TRUE(fs::exists(out / (std::string(c) + ".gp"))) << c;
    EXPECT_FALSE(fs::exists(out / (std::string(c) + ".png"))) << c;
  }
  EXPECT_TRUE(fs::exists(out / "animation.csv"));
  EXPECT_TRUE(fs::exists(out / "animation.gp"));
  EXPECT_FALSE(fs::exists(out / "animation.gif"));
  std::size_t notices = 0;
  for (std::stringstream ss(err); std::getline(ss, err);)
    if (err.find("gnuplot") != std::string::npos) ++notices;
  EXPECT_EQ(notices, 1u);
}

// simulate --plot without gnuplot: the run, its shape and the plots' data and scripts, one notice.
TEST(Plot, SimulatePlotWithoutGnuplotWritesTheDataWithOneNotice) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path out = scratch("simulate_no_gnuplot"), empty = scratch("empty_path_2");
  fs::create_directories(empty);
  std::string err;
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.1", "--plot", "--quiet", "--out", out.string()}, &err, {"PATH=" + empty.string()}), 0)
      << err;
  for (const char* f : {"history.csv", "summary.json", "shape.csv", "loads.csv", "plots/tip.csv", "plots/tip.gp", "plots/animation.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "plots" / "tip.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "animation.gif"));
  std::size_t notices = 0;
  for (std::stringstream ss(err); std::getline(ss, err);)
    if (err.find("gnuplot is not on PATH") != std::string::npos) ++notices;
  EXPECT_EQ(notices, 1u);
}

// A gnuplot that fails (here a stand-in that exits 1) is the environment's failure, not the
// input's nor a computation's: `plot` exits 2 through the one mapping (docs/architecture.md
// "Failures and errors"), naming the chart, with no half-drawn picture. `simulate --plot` has
// written its run by then: exit 1, the run kept.
TEST(Plot, AFailingGnuplotIsAnEnvironmentError) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path run_dir = scratch("failing_gnuplot_run"), out = scratch("failing_gnuplot_plots");
  const fs::path fake = scratch("failing_gnuplot_bin");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.2", "--quiet", "--out", run_dir.string()}), 0);
  fs::create_directories(fake);
  std::ofstream(fake / "gnuplot") << "#!/bin/sh\nexit 1\n";
  fs::permissions(fake / "gnuplot", fs::perms::owner_all);
  std::string err;
  EXPECT_EQ(run({"plot", run_dir.string(), "--out", out.string(), "--no-animation", "--quiet"}, &err, {"PATH=" + fake.string()}), 2)
      << err;
  EXPECT_NE(err.find("flexkane plot: gnuplot failed to draw"), std::string::npos) << err;
  EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
  EXPECT_TRUE(flexkane::test::temporary_files(out).empty());
  for (const char* c : kCharts) EXPECT_FALSE(fs::exists(out / (std::string(c) + ".png"))) << c;

  const fs::path sim = scratch("failing_gnuplot_simulate");
  EXPECT_EQ(run({"simulate", scene, "--t-end", "0.1", "--plot", "--quiet", "--out", sim.string()}, &err, {"PATH=" + fake.string()}), 1)
      << err;
  EXPECT_NE(err.find("flexkane: plotting " + sim.string() + ": gnuplot failed to draw"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(sim / "history.csv"));
  EXPECT_TRUE(fs::exists(sim / "summary.json"));
}

// gnuplot exits 0 after writing a cut-off SVG when the disk fills (measured on a 64 KiB tmpfs:
// 4096 bytes). Here a stand-in runs the real gnuplot and then cuts every SVG it drew to 4096
// bytes: the picture is not whole, so plot exits 2 naming it, and no cut-off picture is renamed
// into place.
TEST(Plot, ACutOffPictureIsNotKept) {
  std::string real;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream dirs(path);
    for (std::string d; real.empty() && std::getline(dirs, d, ':');)
      if (!d.empty() && fs::exists(fs::path(d) / "gnuplot")) real = (fs::path(d) / "gnuplot").string();
  }
  if (real.empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path run_dir = scratch("cut_off_run"), out = scratch("cut_off_plots"), fake = scratch("cut_off_bin");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.2", "--quiet", "--out", run_dir.string()}), 0);
  fs::create_directories(fake);
  std::ofstream(fake / "gnuplot") << "#!/bin/sh\n'" << real << "' \"$@\" || exit $?\n"
                                  << "for f in \"$(dirname \"$1\")\"/*.svg; do [ -f \"$f\" ] && truncate -s 4096 \"$f\"; done\n"
                                  << "exit 0\n";
  fs::permissions(fake / "gnuplot", fs::perms::owner_all);
  std::string err;
  const std::string path = "PATH=" + fake.string() + ":/usr/bin:/bin";
  EXPECT_EQ(run({"plot", run_dir.string(), "--out", out.string(), "--no-animation", "--quiet"}, &err, {path}), 2) << err;
  EXPECT_NE(err.find("missing or incomplete (is the disk full?"), std::string::npos) << err;
  EXPECT_TRUE(flexkane::test::temporary_files(out).empty());
  for (const char* c : kCharts) EXPECT_FALSE(fs::exists(out / (std::string(c) + ".svg"))) << c;
}

// Bad input: exit 2, a message naming what is wrong, nothing written.
TEST(Plot, BadArgumentsExitTwoAndWriteNothing) {
  const std::string scene = std::string(FLEXKANE_SOURCE_DIR) + "/scenes/problem1_case2.toml";
  const fs::path good = scratch("good_run");
  ASSERT_EQ(run({"simulate", scene, "--t-end", "0.2", "--shape", "--quiet", "--out", good.string()}), 0);
  const fs::path out = scratch("bad_out");
  auto expect_refused = [&](const std::vector<std::string>& args, const std::string& message) {
    std::string err;
    EXPECT_EQ(run(args, &err), 2) << err;
    EXPECT_NE(err.find(message), std::string::npos) << "expected '" << message << "' in: " << err;
    EXPECT_FALSE(fs::exists(out)) << "nothing may be written";
    fs::remove_all(out);
  };
  expect_refused({"plot", scratch("missing").string(), "--out", out.string()}, "no such run directory");
  const fs::path empty = scratch("no_history");
  fs::create_directories(empty);
  expect_refused({"plot", empty.string(), "--out", out.string()}, "no history.csv");

  // Damaged files, each in a copy of the good run: file:line and what was expected.
  const std::string history = read(good / "history.csv");
  const std::string header = history.substr(0, history.find('\n'));
  struct Damage {
    const char* file;
    std::string text;
    const char* message;
  };
  const std::string row2 = history.substr(history.find('\n') + 1, history.find('\n', history.find('\n') + 1) - history.find('\n') - 1);
  const std::vector<Damage> damages{
      {"history.csv", "", "history.csv:1: expected a header row"},
      {"history.csv", header + "\n", "no rows below the header"},
      {"history.csv", "t,x_left\n0,1\n", "history.csv:1: no column 'y_left'"},
      {"history.csv", header + "\n" + row2 + "\n0,abc\n", "history.csv:3: expected"},
      {"history.csv", header + "\n" + row2 + "\n" + row2 + "\n", "history.csv:3: column 't': times must increase"},
      {"history.csv", header + "\n" + std::string(row2).replace(0, row2.find(','), "zzz") + "\n", "history.csv:2: column 't': expected a number, got 'zzz'"},
      {"summary.json", "{\"method\": ", "summary.json: not valid JSON"},
      {"shape.csv", "t,s,x,y\n0,0,0,0\n", "shape.csv:2: expected at least two stations"},
      {"shape.csv", "t,s,x\n", "shape.csv:1: no column 'y'"},
      {"loads.csv", "t\n0\n", "loads.csv: expected one row per history sample"}};
  for (const auto& d : damages) {
    const fs::path copy = scratch("damaged");
    fs::copy(good, copy, fs::copy_options::recursive);
    std::ofstream(copy / d.file, std::ios::trunc) << d.text;
    expect_refused({"plot", copy.string(), "--out", out.string()}, d.message);
  }
  // Flags: NaN, inf, negative, zero, 2^32 + 2, wrong type; an output that cannot be written.
  for (const char* v : {"nan", "inf", "-3", "0", "4294967298", "ten", "2.5", ""})
    expect_refused({"plot", good.string(), "--out", out.string(), "--frames", v}, "--frames: expected");
  for (const char* v : {"nan", "inf", "-inf", "-1", "0", "1e300", "fast", ""})
    expect_refused({"plot", good.string(), "--out", out.string(), "--fps", v}, "--fps: expected");
  expect_refused({"plot", good.string(), "--out", out.string(), "--no-animation=2"}, "--no-animation is a switch and takes no value; got '--no-animation=2'");
  expect_refused({"plot", good.string(), "--out", out.string(), "--quiet=nan"}, "--quiet is a switch and takes no value; got '--quiet=nan'");
  expect_refused({"simulate", scene, "--t-end", "0.1", "--out", out.string(), "--plot=2"}, "--plot is a switch and takes no value; got '--plot=2'");
  expect_refused({"simulate", scene, "--t-end", "0.1", "--out", out.string(), "--shape=4294967298"}, "--shape is a switch and takes no value; got '--shape=4294967298'");
  expect_refused({"plot", good.string(), "--out", (good / "history.csv").string()}, "exists and is not a directory");
  expect_refused({"plot", good.string(), "--out", "/proc/flexkane-plot"}, "cannot be created");
  expect_refused({"plot", good.string(), "--out", ""}, "--out: expected an output directory, got an empty path");
  expect_refused({"plot", good.string(), "--compare"}, "--compare");
  expect_refused({"plot", good.string(), "--compare", scratch("missing2").string(), "--out", out.string()}, "no such run directory");
  EXPECT_FALSE(fs::exists(good / "plots"));
}

}  // namespace
