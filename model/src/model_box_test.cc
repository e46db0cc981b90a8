#include "riderless/model/model_box.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace riderless::model {
namespace {

TEST(ModelBox, ParsesEachTermOnce) {
  const ModelBox b = ParseModelBox("gravity=0.27,stiffness=0.15");
  EXPECT_DOUBLE_EQ(b[ModelTerm::kGravity], 0.27);
  EXPECT_DOUBLE_EQ(b[ModelTerm::kStiffness], 0.15);
  EXPECT_EQ(b[ModelTerm::kDamping], 0.0);
  EXPECT_EQ(b[ModelTerm::kInput], 0.0);
  EXPECT_EQ(FormatModelBox(b), "gravity=0.27,stiffness=0.15");
  EXPECT_TRUE(ParseModelBox("").empty());
  EXPECT_EQ(FormatModelBox(ParseModelBox("")), "");
  EXPECT_EQ(FormatModelBox(ParseModelBox("input=0.1,damping=0")), "input=0.1");
}

TEST(ModelBox, RefusesWhatIsNotABoxAndSaysTheForm) {
  for (const char* bad : {"gravity", "gravity=", "gravity=0.5", "gravity=-0.1", "gravity=nan",
                          "gravity=0.1x", "mass=0.1", "gravity=0.1,gravity=0.2", "gravity=0.1,",
                          ",gravity=0.1", "gravity=inf", "gravity=0.1,,stiffness=0.2",
                          "gravity= 0.1", "gravity=+0.1", "gravity=0x0.1"}) {
    try {
      ParseModelBox(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("'") + bad + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("expected TERM=W"), std::string::npos) << what;
    }
  }
}

TEST(ModelBox, ScalesOnlyItsTermAndNeverTheKinematics) {
  const LpvModel m = PaperPrototype();
  for (int t = 0; t < kModelTerms; ++t) {
    std::array<double, kModelTerms> f{1.0, 1.0, 1.0, 1.0};
    f[t] = 1.2;
    const LpvModel s = ScaleModelTerms(m, f);
    const Matrix4 d0 = s.A0() - m.A0(), d1 = s.A1() - m.A1(), d2 = s.A2() - m.A2();
    const Vector4 db = s.B() - m.B();
    // Rows 0 and 1 are φ̇ = φ̇, δ̇ = δ̇: exact, whatever the box.
    EXPECT_EQ(d0.topRows<2>().norm() + d1.topRows<2>().norm() + d2.topRows<2>().norm(), 0.0);
    const auto term = static_cast<ModelTerm>(t);
    EXPECT_EQ(d0.norm() != 0, term == ModelTerm::kGravity) << ToString(term);
    EXPECT_EQ(d1.norm() != 0, term == ModelTerm::kDamping) << ToString(term);
    EXPECT_EQ(d2.norm() != 0, term == ModelTerm::kStiffness) << ToString(term);
    EXPECT_EQ(db.norm() != 0, term == ModelTerm::kInput) << ToString(term);
    EXPECT_EQ(s.E(), m.E());
  }
  const LpvModel g = ScaleModelTerms(m, {1.27, 1.0, 1.0, 1.0});
  EXPECT_NEAR((g.A0().bottomLeftCorner<2, 2>() - 1.27 * m.A0().bottomLeftCorner<2, 2>()).norm(), 0, 1e-12);
  EXPECT_EQ(g.name(), "paper@gravity=1.27");
  EXPECT_THROW(ScaleModelTerms(m, {NAN, 1.0, 1.0, 1.0}), std::invalid_argument);
}

TEST(ModelBox, ItsVerticesAverageToTheNominalModel) {
  const LpvModel m = PaperPrototype();
  EXPECT_EQ(ModelBoxVertices(m, ModelBox{}).size(), 1u);
  const auto v = ModelBoxVertices(m, ParseModelBox("gravity=0.2,damping=0.1,input=0.3"));
  ASSERT_EQ(v.size(), 8u);
  for (const double speed : {0.5, 2.1, 4.0}) {
    Matrix4 a = Matrix4::Zero();
    Vector4 b = Vector4::Zero();
    for (const auto& x : v) {
      a += x.A(speed) / 8.0;
      b += x.B() / 8.0;
    }
    EXPECT_NEAR((a - m.A(speed)).norm(), 0, 1e-12) << speed;
    EXPECT_NEAR((b - m.B()).norm(), 0, 1e-12);
  }
}

}  // namespace
}  // namespace riderless::model
