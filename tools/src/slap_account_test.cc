// The slap account: the in-process run reproduces the shipped scenario's figures, the fitted
// pulse hits the paper's peak, and the observables come out of a record as the paper reads
// them off its figures.

#include "slap_account.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

namespace riderless::tools {
namespace {

const std::string kSchedules = RIDERLESS_GAINS_SCHEDULES;

TEST(SlapAccountTest, MeasuresARecordAsThePaperReadsItsFigure) {
  // A made-up roll: −2.75° at 0.6 s, decaying as e^(−0.26 (t − 0.6)).
  plant::Record r;
  for (int i = 0; i <= 1050; ++i) {
    const double t = i * 0.01;
    const double phi = (t < 0.6 ? -2.75 * t / 0.6 : -2.75 * std::exp(-0.26 * (t - 0.6))) * M_PI / 180.0;
    r.rows.push_back({t, phi, 0.01 * phi, 0, 0, 2.0, 0.2, 0.2, 0, 0, 0, 0, 0, 0, 0,
                      plant::CommandSample::Status::kFresh});
  }
  const SlapResponse s = MeasureSlap(r, 0.08, -26.0);
  EXPECT_NEAR(s.peak_deg, -2.75, 1e-9);
  EXPECT_NEAR(s.peak_t, 0.6, 1e-9);
  EXPECT_NEAR(s.below_075_t, 0.6 + std::log(2.75 / 0.75) / 0.26, 0.011);
  EXPECT_NEAR(s.tail_decay, 0.26, 0.002);
  EXPECT_NEAR(s.impulse_Nms, 2.08, 1e-12);
  EXPECT_NEAR(s.steer_max_deg, 0.0275, 1e-6);
  EXPECT_DOUBLE_EQ(s.torque_max, 0.2);
  EXPECT_EQ(s.saturated_s, 0.0);
}

TEST(SlapAccountTest, FitsThePulseToThePapersPeakForBothSchedules) {
  for (const char* name : {"/paper-prototype.json", "/paper-gain-size.json"}) {
    const gains::GainSchedule s = gains::ParseGainScheduleFile(kSchedules + name);
    const SlapResponse shipped = SimulateSlap(s, 0.082);
    const SlapResponse fit = FitSlapPulse(s);
    EXPECT_NEAR(fit.peak_deg, -2.75, 0.02) << name;
    EXPECT_LT(fit.pulse_s, shipped.pulse_s) << name;  // both lean further than −2.75° at 0.082 s
    EXPECT_LT(shipped.peak_deg, -2.75) << name;
    EXPECT_GT(fit.tail_decay, 0.26) << name;  // faster than the paper's tail
    EXPECT_LE(fit.torque_max, 1.5 + 1e-12) << name;
    std::printf("%s: shipped pulse peak %.2f° at %.2f s; fitted %.1f ms: peak at %.2f s, below 0.75° "
                "from %.2f s, decay %.2f 1/s, steer %.2f°, torque %.2f N·m, saturated %.2f s\n",
                name, shipped.peak_deg, shipped.peak_t, fit.pulse_s * 1e3, fit.peak_t, fit.below_075_t,
                fit.tail_decay, fit.steer_max_deg, fit.torque_max, fit.saturated_s);
  }
}

TEST(SlapAccountTest, TheSlowestPoleOfTheShippedLoopIsFasterThanThePapersTail) {
  const gains::GainSchedule s = gains::ParseGainScheduleFile(kSchedules + "/paper-prototype.json");
  EXPECT_LT(SlowestPole(s, 1.6, 2.1), -1.0);
}

}  // namespace
}  // namespace riderless::tools
