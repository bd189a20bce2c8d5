// The right-hand side allocates nothing (issue: "nothing is allocated in the hot path").
// This executable compiles the runtime's system with EIGEN_RUNTIME_NO_MALLOC, so any Eigen
// heap allocation while allocations are forbidden aborts, and counts operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "flexkane/kernels.hpp"
#include "flexkane/modal_system.hpp"

namespace {
std::atomic<long> g_news{0};
}

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

flexkane::Scene scene() {
  flexkane::Scene s;
  s.beam = {1.0, 1e4, 500.0, 10.0};
  flexkane::Load T;
  T.name = "torque";
  T.kind = flexkane::Load::Kind::torque;
  T.history.kind = flexkane::TimeHistory::Kind::smooth_trapezoid;
  T.history.amplitude = 40;
  T.history.t_rise = 2;
  T.history.t_final = 5;
  flexkane::Load R;
  R.name = "force";
  R.kind = flexkane::Load::Kind::force;
  R.direction = flexkane::Direction::n1;
  R.history.kind = flexkane::TimeHistory::Kind::scaled;
  R.history.source = "torque";
  R.history.factor = 0.1;
  s.loads = {T, R};
  return s;
}

TEST(NoAlloc, RhsAllocatesNothing) {
  const auto sc = scene();
  struct Case {
    const char* model;
    flexkane::MassSolve solve;
  };
  for (const Case c : {Case{"present_2x3", flexkane::MassSolve::structured}, Case{"present_2x3", flexkane::MassSolve::lu},
                       Case{"present_sym_2x3", flexkane::MassSolve::cholesky}, Case{"present_3x5", flexkane::MassSolve::structured}}) {
    const fk_model_info* info = flexkane::find_shipped_kernel(c.model);
    ASSERT_NE(info, nullptr);
    flexkane::ModalSystem sys(*info, sc, c.solve);
    std::vector<double> y(sys.dimension(), 0.0), dy(sys.dimension(), 0.0);
    y[sys.n() - 1] = 0.9;
    y[2 * sys.n() - 1] = 0.5;
    const long before = g_news.load();
    Eigen::internal::set_is_malloc_allowed(false);
    int rc = 0;
    for (int i = 0; i < 100; ++i) rc |= sys.rhs(0.01 * i, y.data(), dy.data());
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(rc, 0) << c.model << ": " << sys.failure().reason;
    EXPECT_EQ(g_news.load() - before, 0) << c.model << " " << flexkane::to_string(c.solve);
  }
}

}  // namespace
