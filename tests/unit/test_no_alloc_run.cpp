// A whole run allocates nothing per output sample but the history row it adds (issue 25 item 4,
// docs/kernel_bench.md "Whole-run overhead"): the same run at two output intervals takes the same
// steps, and the difference of their operator new counts is the difference of their sample counts,
// for the modal methods (with and without the mass columns, at step ends and interpolated inside
// steps) and the FE. Counts, never times.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "flexkane/run.hpp"
#include "unit_scenes.hpp"

namespace {
std::atomic<long> g_news{0};
}

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer owns malloc: operator new is counted (Eigen's heap allocations, which go to malloc,
// are counted in the plain build).
void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#else
// Every heap allocation of the process, the shared libraries' and Eigen's too (operator new calls
// malloc): glibc's malloc, counted.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  ++g_news;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  ++g_news;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  ++g_news;
  return __libc_realloc(p, n);
}
}
#endif

namespace {

using flexkane::Method;
using flexkane::Scene;

struct Counted {
  long news = 0, samples = 0, steps = 0;
};

Counted counted_run(Scene s, double interval, bool mass_columns) {
  s.output.interval = interval;
  flexkane::SimulateOptions o;
  o.mass_health = mass_columns;
  flexkane::run(s, o);  // the kernel found and loaded, the process's tables made
  const long before = g_news.load();
  const flexkane::RunResult r = flexkane::run(s, o);
  const long news = g_news.load() - before;
  EXPECT_TRUE(r.ok) << r.reason;
  return {news, static_cast<long>(r.history.rows.size()), r.steps};
}

Scene alpha(Method method) {
  Scene s = flexkane::test::problem2();
  s.method = method;
  s.stretch_treatment = flexkane::StretchTreatment::dynamic;
  s.integrator.stepper = flexkane::Stepper::generalized_alpha;
  s.integrator.step = 0.02;
  s.integrator.rtol = 1e-6;
  s.integrator.atol = 1e-8;
  s.output.t_end = 3;
  return s;
}

void expect_one_allocation_a_sample(const char* what, const Scene& s, bool mass_columns) {
  // 0.02 s: every sample at a step's end for the 20 ms steps; 0.005 s: three of four inside one.
  const Counted coarse = counted_run(s, 0.02, mass_columns), fine = counted_run(s, 0.005, mass_columns);
  ASSERT_EQ(coarse.steps, fine.steps) << what << ": the output interval changed the steps";
  ASSERT_GT(fine.samples, coarse.samples + 100) << what;
  EXPECT_EQ(fine.news - coarse.news, fine.samples - coarse.samples)
      << what << (mass_columns ? " (mass columns)" : "") << ": " << fine.news << " allocations for " << fine.samples
      << " samples, " << coarse.news << " for " << coarse.samples;
}

TEST(NoAllocRun, ModalRunsAllocateOnlyTheirRowsPerSample) {
  for (bool columns : {true, false}) {
    expect_one_allocation_a_sample("present 2x3, generalized-alpha", alpha(Method::present), columns);
    expect_one_allocation_a_sample("nonlinear 2x3, generalized-alpha", alpha(Method::nonlinear), columns);
    Scene rkf45 = flexkane::test::problem2();
    rkf45.integrator.stepper = flexkane::Stepper::rkf45;
    rkf45.integrator.rtol = 1e-5;
    rkf45.integrator.atol = 1e-7;
    rkf45.output.t_end = 3;
    expect_one_allocation_a_sample("present 2x3, rkf45", rkf45, columns);
  }
}

TEST(NoAllocRun, FeRunsAllocateOnlyTheirRowsPerSample) {
  Scene s = flexkane::test::problem2();
  s.method = Method::fe;
  s.fe.elements = 2;
  s.fe.time_step = 0.02;
  s.output.t_end = 3;
  expect_one_allocation_a_sample("FE, 2 elements, 20 ms", s, false);
}

}  // namespace
