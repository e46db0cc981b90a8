#define EIGEN_RUNTIME_NO_MALLOC
#include "riderless/model/discretize.h"

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "riderless/model/model_loader.h"

// Counting global operator new: the ZOH call must not allocate. (GCC cannot see that the
// replaced new and delete are a malloc/free pair.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace riderless::model {
namespace {

// Classical RK4 of ẋ = A x + B u + E T over dt with n sub-steps.
Vector4 Rk4(const Matrix4& a, const Vector4& forcing, Vector4 x, double dt, int n) {
  const double h = dt / n;
  auto f = [&](const Vector4& y) -> Vector4 { return a * y + forcing; };
  for (int i = 0; i < n; ++i) {
    const Vector4 k1 = f(x);
    const Vector4 k2 = f(x + 0.5 * h * k1);
    const Vector4 k3 = f(x + 0.5 * h * k2);
    const Vector4 k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

class DiscretizeTest : public ::testing::TestWithParam<const char*> {};

TEST_P(DiscretizeTest, MatchesFineRk4OverOnePeriod) {
  // Accepted error: 1e-12 absolute per entry over one 10 ms period. RK4 with 1000 sub-steps
  // of 10 µs has a truncation error ~ (‖A‖h)⁵ ≈ 1e-18 per step, so the difference is the
  // rounding of both methods.
  const LpvModel model = LoadModel(GetParam());
  const double dt = 0.01;
  for (double v : {0.0, 1.0, 2.5, 5.0, 10.0}) {
    const DiscreteModel d = DiscretizeZoh(model, v, dt);
    const Matrix4 a = model.A(v);
    for (int j = 0; j < 4; ++j) {
      const Vector4 col = Rk4(a, Vector4::Zero(), Vector4::Unit(j), dt, 1000);
      EXPECT_LT((d.Ad.col(j) - col).cwiseAbs().maxCoeff(), 1e-12) << "v=" << v << " j=" << j;
    }
    EXPECT_LT((d.Bd - Rk4(a, model.B(), Vector4::Zero(), dt, 1000)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((d.Ed - Rk4(a, model.E(), Vector4::Zero(), dt, 1000)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_P(DiscretizeTest, LongRunMatchesRk4) {
  // 3 s (300 periods) at 2 m/s with a constant steer torque and roll torque: the unstable
  // bicycle grows by e^(3.x·3) so compare relatively. Accepted: 1e-9 relative.
  const LpvModel model = LoadModel(GetParam());
  const double dt = 0.01, v = 2.0, u = 0.1, t_phi = 0.5;
  const DiscreteModel d = DiscretizeZoh(model, v, dt);
  Vector4 x(0.01, 0.0, 0.0, 0.0), ref = x;
  const Vector4 forcing = model.B() * u + model.E() * t_phi;
  for (int k = 0; k < 300; ++k) {
    x = d.Ad * x + d.Bd * u + d.Ed * t_phi;
    ref = Rk4(model.A(v), forcing, ref, dt, 50);
  }
  EXPECT_LT((x - ref).norm() / ref.norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Models, DiscretizeTest, ::testing::Values("paper", "benchmark"));

TEST(DiscretizeNoAllocTest, CallPathDoesNotAllocate) {
  const LpvModel model = PaperPrototype();
  DiscreteModel d;
  DiscretizeZoh(model, 1.0, 0.01, &d);  // warm-up
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 100; ++i) DiscretizeZoh(model, 0.05 * i, 0.01, &d);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(DiscretizeNoAllocTest, RejectsBadArguments) {
  const LpvModel model = PaperPrototype();
  EXPECT_THROW(DiscretizeZoh(model, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(DiscretizeZoh(model, std::nan(""), 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::model
