// The bicycle on real sensors, closed through the shipped schedule, in-process with the
// classes riderless-plant and riderless-controller run (BicycleSimulator with its
// SensorChain and StateEstimator, PlantLoop, GainScheduledController on the shipped
// schedule file): issue 29's "Done when" on simulated time, fast enough for every test run.
// tests/sensors_closed_loop_test.cc runs shorter versions through the real services.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "riderless/controller/gain_scheduled_controller.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/model/lpv_model.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/run_summary.h"
#include "riderless/plant/scenario.h"
#include "sensor_run.h"

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// One hour at walking pace and at 3 m/s, the gyro's bias wandering (0.18 °/s 1σ by the
// hour's end), the accelerometer vibrating: upright, |φ| < 1° after the first minute.
TEST(SensorClosedLoop, AnHourAtOneAndThreeMetresPerSecondStaysWithinADegree) {
  for (const double v : {1.0, 3.0}) {
    SensorRunSpec spec;
    spec.v = v;
    spec.duration_s = 3600;
    const auto start = std::chrono::steady_clock::now();
    const SensorRunResult r = RunWithSensors(spec);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("v = %.1f m/s, 1 h: %s, |phi| max after 60 s %.3f deg, at the end %.3f deg, "
                "phi error rms %.3f deg, max %.3f deg, bias error at the end %.4f deg/s "
                "(true bias %.4f deg/s), wall %.2f s\n",
                v, r.fallen ? "FELL" : "upright", r.phi_max_after_settle / kDeg,
                std::abs(r.phi_final) / kDeg, r.phi_error_rms / kDeg, r.phi_error_max / kDeg,
                r.bias_error_final / kDeg, r.true_bias_final / kDeg, wall);
    EXPECT_FALSE(r.fallen) << v;
    EXPECT_LT(r.phi_max_after_settle, 1.0 * kDeg) << v;
    EXPECT_EQ(r.periods, 360000u) << v;
  }
}

// A gyro that drifts hard: its bias rising by 2 °/s over the hour (40 times the default
// start bias) and wandering three times as fast (0.54 °/s 1σ by the end): the estimator
// follows it, the roll stays put. (Ten times as fast, 1.8 °/s: |φ| reached 1.03°.)
TEST(SensorClosedLoop, AnHourWithAGyroDriftingTwoDegreesPerSecondStaysWithinADegree) {
  SensorRunSpec spec;
  spec.v = 3.0;
  spec.duration_s = 3600;
  spec.sensors.gyro_bias_drift = 2.0 * kDeg / 3600;
  spec.sensors.gyro_bias_walk *= 3;
  const SensorRunResult r = RunWithSensors(spec);
  std::printf("3 m/s, 1 h, bias drifting 2 deg/s/h: |phi| max after 60 s %.3f deg, bias %.3f deg/s "
              "at the end (estimate off by %.4f deg/s)\n", r.phi_max_after_settle / kDeg,
              r.true_bias_final / kDeg, r.bias_error_final / kDeg);
  EXPECT_FALSE(r.fallen);
  EXPECT_GT(std::abs(r.true_bias_final), 1.0 * kDeg);
  EXPECT_LT(std::abs(r.bias_error_final), 0.1 * kDeg);
  EXPECT_LT(r.phi_max_after_settle, 1.0 * kDeg);
}

// The prototype's own chain (the gyro integrated, bias not removed): it drifts and falls,
// what issue 29 saw through the services; the estimator is what keeps it up.
TEST(SensorClosedLoop, ThePrototypesIntegratingChainFallsOnTheSameSensors) {
  SensorRunSpec spec;
  spec.v = 1.0;
  spec.duration_s = 600;
  spec.sensors.estimator.mode = StateEstimatorConfig::Mode::kIntegrate;
  const SensorRunResult r = RunWithSensors(spec);
  EXPECT_TRUE(r.fallen || r.phi_max_after_settle > 5 * kDeg) << r.phi_max_after_settle / kDeg;
}

// Issue 29's second "Done when", in-process: the speed read 10 % high and 10 % low, the
// paper's controlled run and constant speeds of 0.5, 1, 2 and 4 m/s stay up, for the shipped
// schedule and for the one designed robust to it (riderless-synth --speed-error 0.1).
TEST(SensorClosedLoop, SpeedReadTenPercentOffStaysUp) {
  for (const std::string& schedule : {ShippedSchedule(), RobustSchedule()}) {
    for (const double scale : {1.1, 0.9}) {
      SensorRunSpec paper;
      paper.schedule = schedule;
      paper.scenario = "paper-controlled";
      paper.duration_s = 10.5;
      paper.settle_s = 10.0;
      paper.sensors.speed_scale = scale;
      const SensorRunResult p = RunWithSensors(paper);
      EXPECT_FALSE(p.fallen) << schedule << " x" << scale;
      for (const double v : {0.5, 1.0, 2.0, 4.0}) {
        SensorRunSpec spec;
        spec.schedule = schedule;
        spec.v = v;
        spec.duration_s = 300;
        spec.sensors.speed_scale = scale;
        const SensorRunResult r = RunWithSensors(spec);
        EXPECT_FALSE(r.fallen) << schedule << " x" << scale << " at " << v;
        EXPECT_LT(r.phi_max_after_settle, 2.0 * kDeg) << schedule << " x" << scale << " at " << v;
      }
    }
  }
}

// Where the two schedules differ: with noise-free sensors and the speed read 10 % high, the
// shipped schedule's loop is unstable at 3 m/s (r = 1.1 is past its r_max = 1.08: the roll
// swings up to the actuator's limit), the robust one's settles.
TEST(SensorClosedLoop, OnlyTheRobustScheduleSettlesWithTheSpeedReadTenPercentHigh) {
  for (const std::string& schedule : {ShippedSchedule(), RobustSchedule()}) {
    SensorRunSpec spec;
    spec.schedule = schedule;
    spec.v = 3.0;
    spec.duration_s = 300;
    SensorConfig& c = spec.sensors;
    c.adc_noise_counts = 0;
    c.gyro_noise = c.gyro_bias = c.gyro_bias_walk = c.gyro_scale_error = 0;
    c.accel_noise = c.accel_vibration = c.accel_bias = c.accel_mount_tilt = c.accel_scale_error = 0;
    c.speed_scale = 1.1;
    c.accelerometer = false;
    const SensorRunResult r = RunWithSensors(spec);
    if (schedule == RobustSchedule()) {
      EXPECT_LT(r.phi_max_after_settle, 0.1 * kDeg);
    } else {
      EXPECT_GT(r.phi_max_after_settle, 5.0 * kDeg);
    }
  }
}

// Below the certified range (0.2 m/s for the shipped schedule) the controller keeps K(0.2)
// (the evaluator clamps the speed; every command says speed_clamped, the monitor warns
// "speed-range"): a stated choice, and `riderless-gains check` states where it ends. On true
// states the sampled loop with K(0.2) is stable down to 0.138 m/s: at 0.16 m/s it holds a
// small lean; at 0.12 m/s nothing in the schedule holds it and it falls.
// On the sensor chain the floor is higher: at low speed a roll offset e in the estimate needs
// a steady steering torque of e·|torque per degree| to hold (check's "offset held": 0.13° at
// 0.2 m/s, 0.43° at 0.5 m/s), and the estimator's error is about 0.1°; the bicycle falls at
// 0.2 m/s and below within a minute, and stays up from 0.25 m/s (docs/sensors.md).
TEST(SensorClosedLoop, BelowTheCertifiedRangeTheEdgesGainsHoldDownToTheStatedSpeed) {
  SensorRunSpec spec;
  spec.phi0_deg = 0.2;
  spec.duration_s = 60;
  spec.settle_s = 30;
  auto run = [&](double v, bool sensors) {
    spec.v = v;
    spec.sensors.enabled = sensors;
    const SensorRunResult r = RunWithSensors(spec);
    std::printf("v = %.2f m/s, %s: %s at %.1f s, |phi| max after 30 s %.3f deg\n", v,
                sensors ? "sensors" : "true states", r.fallen ? "fell" : "upright", r.t_end,
                r.phi_max_after_settle / kDeg);
    return r;
  };
  const SensorRunResult held = run(0.16, false);
  EXPECT_FALSE(held.fallen);
  EXPECT_LT(held.phi_max_after_settle, 0.01 * kDeg);
  EXPECT_TRUE(run(0.12, false).fallen);
  for (const double v : {0.25, 0.3}) {
    const SensorRunResult up = run(v, true);
    EXPECT_FALSE(up.fallen) << v;
    EXPECT_LT(up.phi_max_after_settle, 1.5 * kDeg) << v;  // 0.96° at 0.25 m/s, 0.73° at 0.3
  }
  // The sensor chain at and below the edge: reported, not asserted (a better estimator would
  // lift the floor, and should not fail a test): fell at 44.5 s at 0.2 m/s, 11.2 s at 0.16.
  for (const double v : {0.2, 0.16}) (void)run(v, true);
}

// The figures behind the test above (docs/sensors.md, "Below the certified speed").
TEST(SensorClosedLoop, DISABLED_LowSpeedFigures) {
  for (const double v : {0.16, 0.18, 0.2, 0.25, 0.3, 0.4, 0.5}) {
    for (const double phi0 : {0.0, 0.05, 0.2, 0.5}) {
      SensorRunSpec spec;
      spec.v = v;
      spec.phi0_deg = phi0;
      spec.duration_s = 60;
      spec.settle_s = 30;
      const SensorRunResult r = RunWithSensors(spec);
      std::printf("v %.2f m/s, phi0 %.2f deg: %s at %.2f s, estimate error max %.3f deg\n", v, phi0,
                  r.fallen ? "fell" : "upright", r.t_end, r.phi_error_max / kDeg);
    }
  }
}

// Diagnostics for tuning (not run by default): prints the error figures at several speeds.
TEST(SensorClosedLoop, DISABLED_Figures) {
  const char* env = std::getenv("RIDERLESS_SENSOR_S");
  const double duration = env != nullptr ? std::atof(env) : 600.0;
  for (const double v : {0.5, 1.0, 2.0, 3.0, 4.0}) {
    for (const double scale : {1.0, 1.1, 0.9}) {
      SensorRunSpec spec;
      if (std::getenv("RIDERLESS_SCHEDULE") != nullptr) spec.schedule = std::getenv("RIDERLESS_SCHEDULE");
      spec.v = v;
      spec.duration_s = duration;
      spec.sensors.speed_scale = scale;
      const SensorRunResult r = RunWithSensors(spec);
      std::printf("v %.1f scale %.2f: %s t %.1f |phi|max>60s %.3f end %.3f, err rms %.3f max %.3f, "
                  "ddelta err rms %.3f deg/s, u rms %.3f, delta rms %.2f deg\n",
                  v, scale, r.fallen ? "FELL" : "up", r.t_end, r.phi_max_after_settle / kDeg,
                  std::abs(r.phi_final) / kDeg, r.phi_error_rms / kDeg, r.phi_error_max / kDeg,
                  r.delta_dot_error_rms / kDeg, r.u_rms, r.delta_rms / kDeg);
    }
  }
}

}  // namespace
}  // namespace riderless::plant

namespace riderless::plant {
namespace {

TEST(SensorClosedLoop, DISABLED_Sources) {
  const double v = std::getenv("RIDERLESS_V") ? std::atof(std::getenv("RIDERLESS_V")) : 3.0;
  auto quiet = [] {
    SensorConfig c = SensorRunSpec::On();
    c.adc_noise_counts = 0;
    c.gyro_noise = 0;
    c.gyro_bias = 0;
    c.gyro_bias_walk = 0;
    c.gyro_scale_error = 0;
    c.accel_noise = 0;
    c.accel_vibration = 0;
    c.accel_bias = 0;
    c.accel_mount_tilt = 0;
    c.accel_scale_error = 0;
    c.accel_resolution = 0;
    c.encoder_timer_resolution = 0;
    return c;
  };
  struct Case { const char* name; SensorConfig c; };
  std::vector<Case> cases;
  SensorConfig off; off.enabled = false;
  cases.push_back({"no sensors", off});
  cases.push_back({"quiet", quiet()});
  { auto c = quiet(); c.adc_noise_counts = 0.5; cases.push_back({"adc noise", c}); }
  { auto c = quiet(); c.gyro_noise = 0.2 * kDeg; cases.push_back({"gyro noise", c}); }
  { auto c = quiet(); c.gyro_bias = 0.05 * kDeg; c.gyro_bias_walk = 0.003 * kDeg; cases.push_back({"gyro bias", c}); }
  { auto c = quiet(); c.accel_vibration = 0.3; c.accel_noise = 0.02; cases.push_back({"accel noise", c}); }
  { auto c = quiet(); c.accel_bias = 0.2; c.accel_mount_tilt = kDeg; c.accel_scale_error = 0.02; cases.push_back({"accel offsets", c}); }
  { auto c = quiet(); c.encoder_timer_resolution = 25e-6; cases.push_back({"encoder grid", c}); }
  cases.push_back({"all", SensorRunSpec::On()});
  for (const auto& k : cases) {
    SensorRunSpec spec;
    spec.v = v;
    spec.duration_s = 300;
    spec.sensors = k.c;
    const SensorRunResult r = RunWithSensors(spec);
    std::printf("%-14s v %.1f: %s |phi|max>60s %.3f err rms %.3f max %.3f ddelta err %.3f delta rms %.2f\n",
                k.name, v, r.fallen ? "FELL" : "up", r.phi_max_after_settle / kDeg,
                r.phi_error_rms / kDeg, r.phi_error_max / kDeg, r.delta_dot_error_rms / kDeg,
                r.delta_rms / kDeg);
  }
}

}  // namespace
}  // namespace riderless::plant

namespace riderless::plant {
namespace {

TEST(SensorClosedLoop, DISABLED_Tuning) {
  const double v = std::getenv("RIDERLESS_V") ? std::atof(std::getenv("RIDERLESS_V")) : 3.0;
  const double vib = std::getenv("RIDERLESS_VIB") ? std::atof(std::getenv("RIDERLESS_VIB")) : 0.3;
  double spec_jerk = 100;
  const double evib = std::getenv("RIDERLESS_EVIB") ? std::atof(std::getenv("RIDERLESS_EVIB")) : 0.3;
  const double an = std::getenv("RIDERLESS_AN") ? std::atof(std::getenv("RIDERLESS_AN")) : 0.1;
  for (const double walk : {0.3}) {
    for (const double jerk : {1.0, 5.0, 20.0, 100.0, 500.0, 3000.0}) {
      spec_jerk = jerk;
      SensorRunSpec spec;
      spec.v = v;
      spec.duration_s = 600;
      spec.sensors.accel_vibration = vib;
      spec.sensors.estimator.gyro_bias_walk = walk * kDeg;
      spec.sensors.estimator.accel_noise = an;
      spec.sensors.estimator.roll_jerk = 1000;
      spec.sensors.estimator.steer_jerk = spec_jerk;
      spec.sensors.estimator.accel_vibration = evib;
      const SensorRunResult r = RunWithSensors(spec);
      const StateEstimator e(spec.sensors.estimator);
      const auto ss = e.SteadyStateAt(v);
      std::printf("walk %.3f jerk %.0f: %s |phi|max>60s %.3f err rms %.3f max %.3f delta rms %.2f ddelta %.3f k_phi %.4f k_b %.5f\n",
                  walk, spec_jerk, r.fallen ? "FELL" : "up", r.phi_max_after_settle / kDeg,
                  r.phi_error_rms / kDeg, r.phi_error_max / kDeg, r.delta_rms / kDeg, r.delta_dot_error_rms / kDeg, ss.k_phi, ss.k_bias);
    }
  }
}

}  // namespace
}  // namespace riderless::plant

namespace riderless::plant {
namespace {

TEST(SensorClosedLoop, DISABLED_Paper) {
  for (const char* sc : {"paper-controlled", "paper-slap"}) {
    for (const double jerk : {5.0, 20.0, 100.0}) {
      for (const double scale : {1.0, 1.1, 0.9}) {
        SensorRunSpec spec;
        spec.scenario = sc;
        spec.duration_s = 10.5;
        spec.settle_s = 5;
        spec.sensors.speed_scale = scale;
        spec.sensors.estimator.steer_jerk = jerk;
        const SensorRunResult r = RunWithSensors(spec);
        std::printf("%s jerk %.0f scale %.1f: %s |phi|max>5s %.3f end %.3f err max %.3f ddelta %.3f sat %.2f\n", sc, jerk, scale,
                    r.fallen ? "FELL" : "up", r.phi_max_after_settle / kDeg, r.phi_final / kDeg,
                    r.phi_error_max / kDeg, r.delta_dot_error_rms / kDeg, r.saturated_s);
      }
    }
  }
}

}  // namespace
}  // namespace riderless::plant

namespace riderless::plant {
namespace {

TEST(SensorClosedLoop, DISABLED_ScaleOnly) {
  const char* sched = std::getenv("RIDERLESS_SCHEDULE");
  for (const double v : {1.0, 2.0, 3.0, 4.0}) {
    for (const bool accel : {true, false}) {
      SensorRunSpec spec;
      if (sched != nullptr) spec.schedule = sched;
      spec.v = v;
      spec.duration_s = 600;
      SensorConfig& c = spec.sensors;
      c.adc_noise_counts = 0; c.gyro_noise = 0; c.gyro_bias = 0; c.gyro_bias_walk = 0; c.gyro_scale_error = 0;
      c.accel_noise = 0; c.accel_vibration = 0; c.accel_bias = 0; c.accel_mount_tilt = 0; c.accel_scale_error = 0;
      c.speed_scale = 1.1;
      c.accelerometer = accel;
      const SensorRunResult r = RunWithSensors(spec);
      std::printf("v %.1f x1.1 accel %d: %s t %.1f |phi|max>60s %.4f end %.4f\n", v, accel, r.fallen ? "FELL" : "up",
                  r.t_end, r.phi_max_after_settle / kDeg, r.phi_final / kDeg);
    }
  }
}

}  // namespace
}  // namespace riderless::plant
