#include "riderless/gains/gain_schedule_evaluator.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "test_schedules.h"

// Counts heap allocations in this test binary, to show that Evaluate() never allocates.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace riderless::gains {
namespace {

TEST(GainScheduleEvaluatorTest, ReproducesTheGridGains) {
  const GainSchedule s = testing::SmallSchedule();
  const GainScheduleEvaluator e(s);
  for (size_t j = 0; j < s.speeds.size(); ++j) {
    const GainAt g = e.Evaluate(s.speeds[j]);
    EXPECT_FALSE(g.clamped);
    EXPECT_LT((g.K - s.K[j]).cwiseAbs().maxCoeff(), 1e-12 * s.K[j].cwiseAbs().maxCoeff());
  }
}

TEST(GainScheduleEvaluatorTest, InterpolatesYAndKbarThePapersWay) {
  const GainSchedule s = testing::SmallSchedule();
  const GainScheduleEvaluator e(s);
  for (double v : {1.25, 1.5, 2.0 + 1e-9, 2.7}) {
    const int j = v < 2.0 ? 0 : 1;
    const double t = v - s.speeds[j];
    const Matrix4 y = (1 - t) * s.Y[j] + t * s.Y[j + 1];
    const RowVector4 kbar = (1 - t) * s.Kbar[j] + t * s.Kbar[j + 1];
    const RowVector4 expected = y.llt().solve(kbar.transpose()).transpose();
    const GainAt g = e.Evaluate(v);
    EXPECT_LT((g.K - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff())
        << "v = " << v;
    // Not the same as interpolating K linearly.
    const RowVector4 linear = (1 - t) * s.K[j] + t * s.K[j + 1];
    if (t > 0.1) {
      EXPECT_GT((g.K - linear).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(GainScheduleEvaluatorTest, LinearKInterpolation) {
  GainSchedule s = testing::SmallSchedule();
  s.interpolation = Interpolation::kLinearK;
  const GainScheduleEvaluator e(s);
  const GainAt g = e.Evaluate(2.25);
  EXPECT_LT((g.K - (0.75 * s.K[1] + 0.25 * s.K[2])).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(GainScheduleEvaluatorTest, ClampsToTheCertifiedRangeAndFlags) {
  GainSchedule s = testing::SmallSchedule();
  s.certified_range = {1.5, 2.5};
  const GainScheduleEvaluator e(s);
  const GainAt lo = e.Evaluate(1.5);
  EXPECT_FALSE(lo.clamped);
  for (double v : {0.0, 1.0, 1.4999, -5.0, -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()}) {
    const GainAt g = e.Evaluate(v);
    EXPECT_TRUE(g.clamped) << v;
    EXPECT_EQ(g.v_used, 1.5);
    EXPECT_EQ(g.K, lo.K);
  }
  const GainAt hi = e.Evaluate(2.5);
  for (double v : {2.5001, 3.0, 100.0, std::numeric_limits<double>::infinity()}) {
    const GainAt g = e.Evaluate(v);
    EXPECT_TRUE(g.clamped) << v;
    EXPECT_EQ(g.v_used, 2.5);
    EXPECT_EQ(g.K, hi.K);
  }
  // The check's view goes to the grid edges instead.
  EXPECT_FALSE(e.EvaluateOnGrid(1.2).clamped);
  EXPECT_TRUE(e.EvaluateOnGrid(0.5).clamped);
}

TEST(GainScheduleEvaluatorTest, NonUniformGrid) {
  GainSchedule s = testing::SmallSchedule();
  s.speeds = {1.0, 1.5, 3.0};
  s.certified_range = {1.0, 3.0};
  const GainScheduleEvaluator e(s);
  EXPECT_LT((e.Evaluate(1.5).K - s.K[1]).cwiseAbs().maxCoeff(), 1e-10);
  const double t = (2.0 - 1.5) / 1.5;
  const Matrix4 y = (1 - t) * s.Y[1] + t * s.Y[2];
  const RowVector4 kbar = (1 - t) * s.Kbar[1] + t * s.Kbar[2];
  EXPECT_LT((e.Evaluate(2.0).K - y.llt().solve(kbar.transpose()).transpose()).cwiseAbs().maxCoeff(),
            1e-10);
}

TEST(GainScheduleEvaluatorTest, EvaluateDoesNotAllocate) {
  const GainSchedule s = testing::SmallSchedule();
  const GainScheduleEvaluator e(s);
  double sum = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 10000; ++i) {
    const GainAt g = e.Evaluate(0.5 + 3.0 * i / 10000.0);
    sum += g.K(0);
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace riderless::gains
