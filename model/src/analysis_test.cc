#include "riderless/model/analysis.h"

#include <cmath>

#include <gtest/gtest.h>

#include "riderless/model/model_loader.h"

namespace riderless::model {
namespace {

TEST(AnalysisTest, PaperEigenvaluesAtStandstill) {
  // The paper prints ±3.23 and ±3.74; the printed A(0) gives ±3.2355 (3.23 is a truncation).
  const auto ev = Eigenvalues(PaperPrototype(), 0.0);
  EXPECT_NEAR(ev[0].real(), 3.74, 0.01);
  EXPECT_NEAR(ev[1].real(), 3.2355, 0.01);
  EXPECT_NEAR(ev[2].real(), -3.2355, 0.01);
  EXPECT_NEAR(ev[3].real(), -3.74, 0.01);
  for (const auto& z : ev) EXPECT_EQ(z.imag(), 0.0);
}

TEST(AnalysisTest, PaperWeaveAndCapsizeSpeeds) {
  // The paper says ≈ 3.4 and ≈ 4.1 m/s; its printed 3–4 digit coefficients give 3.32, 4.04.
  const LpvModel p = PaperPrototype();
  const auto weave = WeaveSpeed(p);
  const auto capsize = CapsizeSpeed(p);
  ASSERT_TRUE(weave && capsize);
  EXPECT_NEAR(*weave, 3.32, 0.01);
  EXPECT_NEAR(*capsize, 4.04, 0.01);
  // Self-stable strictly between them, unstable just outside.
  EXPECT_LT(MaxRealPart(p, 0.5 * (*weave + *capsize)), 0.0);
  EXPECT_GT(MaxRealPart(p, *weave - 0.01), 0.0);
  EXPECT_GT(MaxRealPart(p, *capsize + 0.01), 0.0);
}

TEST(AnalysisTest, WeavePairFormsNearHalfAMetrePerSecond) {
  // "λ1 and λ3 meet and become complex conjugate at v ≈ 0.5 m/s".
  const LpvModel p = PaperPrototype();
  EXPECT_EQ(Eigenvalues(p, 0.3)[0].imag(), 0.0);
  EXPECT_NE(Eigenvalues(p, 0.8)[0].imag(), 0.0);
}

TEST(AnalysisTest, NoCrossingGivesNullopt) {
  const LpvModel p = PaperPrototype();
  SpeedSearch low{0.0, 2.0, 0.01, 1e-12};
  EXPECT_FALSE(WeaveSpeed(p, low).has_value());
  EXPECT_FALSE(CapsizeSpeed(p, low).has_value());
  SpeedSearch bad{1.0, 0.0, 0.01, 1e-12};
  EXPECT_THROW(WeaveSpeed(p, bad), std::invalid_argument);
}

TEST(AnalysisTest, SteeringControlsThePaperBicycleOverTheDesignRange) {
  const LpvModel p = PaperPrototype();
  for (const ControllabilityReport& r : ControllabilityOverSpeeds(p, 0.0, 5.0, 0.25)) {
    EXPECT_GT(r.scaled_krylov, 0.0) << "v = " << r.v;
    // At standstill the steering reaches the faster roll mode (λ ≈ 3.74) only through the
    // inertial coupling: barely controllable (pbh ≈ 6e-4). From walking pace on, ≥ 1e-2.
    EXPECT_GT(r.worst_unstable_pbh, r.v < 0.5 ? 1e-4 : 1e-2) << "v = " << r.v;
    for (const auto& m : r.modes) {
      EXPECT_GT(m.pbh, 0.0);
      if (!std::isnan(m.modal)) {
        EXPECT_GT(m.modal, 0.0);
        EXPECT_LE(m.modal, 1.0 + 1e-12);
      }
    }
  }
  EXPECT_EQ(ControllabilityOverSpeeds(p, 0.0, 5.0, 0.25).size(), 21u);
  EXPECT_THROW(ControllabilityOverSpeeds(p, 0.0, 5.0, 0.0), std::invalid_argument);
}

TEST(AnalysisTest, PbhDetectsAnUncontrollableMode) {
  // Roll decoupled from steer and from the input: the roll modes (±2) cannot be reached.
  Matrix4 a0 = Matrix4::Zero();
  a0(0, 2) = 1;
  a0(1, 3) = 1;
  a0(2, 0) = 4;   // φ̈ = 4 φ  → λ = ±2
  a0(3, 1) = -1;  // δ̈ = −δ + u
  const LpvModel m("decoupled", a0, Matrix4::Zero(), Matrix4::Zero(), Vector4(0, 0, 0, 1),
                   Vector4(0, 0, 1, 0));
  const ControllabilityReport r = Controllability(m, 0.0);
  EXPECT_LT(r.worst_unstable_pbh, 1e-12);
  EXPECT_LT(r.scaled_krylov, 1e-12);
  EXPECT_NEAR(r.modes[0].eigenvalue.real(), 2.0, 1e-12);
  EXPECT_LT(r.modes[0].modal, 1e-12);
}

}  // namespace
}  // namespace riderless::model
