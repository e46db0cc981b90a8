#pragma once

/// @file
/// A box of model errors (issue 29): each physical term of A(v) = A0 + v·A1 + v²·A2 and B
/// scaled by its own factor in [1 − w, 1 + w]. The terms are those of the second-order form
/// M q̈ + v C1 q̇ + (K0 + v² K2) q = f that every bicycle model here comes from:
///   gravity    A0's lower-left block, −M⁻¹K0 (the pendulum's stiffness, g·K0)
///   damping    A1's lower-right block, −M⁻¹C1 (the v·q̇ terms: gyroscopic, trail)
///   stiffness  A2's lower-left block, −M⁻¹K2 (the v² terms: steering's centrifugal effect)
///   input      B, M⁻¹'s steer column (the actuator's torque per command)
/// The kinematic rows (φ̇, δ̇ are the rates) are exact and never scaled. A(v)·Y + B·K̄ is
/// affine in each factor, so an LMI in it that holds at the box's vertices holds on the whole
/// box: the synthesis imposes its rate condition (8) at every vertex.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "riderless/model/lpv_model.h"

namespace riderless::model {

enum class ModelTerm { kGravity = 0, kDamping = 1, kStiffness = 2, kInput = 3 };
inline constexpr int kModelTerms = 4;

/// "gravity", "damping", "stiffness", "input".
const char* ToString(ModelTerm term);
/// The term ToString names `name`; nullopt for any other.
std::optional<ModelTerm> ParseModelTerm(std::string_view name);

/// The relative half-width of each term's box, indexed by ModelTerm: factor ∈ [1 − w, 1 + w].
struct ModelBox {
  std::array<double, kModelTerms> half_width{};
  double& operator[](ModelTerm t) { return half_width[static_cast<int>(t)]; }
  double operator[](ModelTerm t) const { return half_width[static_cast<int>(t)]; }
  /// No term is uncertain.
  bool empty() const;
};

/// The largest half-width accepted: a term off by half or more is not a model any more.
inline constexpr double kMaxModelBoxHalfWidth = 0.5;

/// Parses "gravity=0.27,stiffness=0.15" (terms as ToString names them, each at most once,
/// half-widths in [0, 0.5)). Throws std::invalid_argument naming the bad part and the form.
ModelBox ParseModelBox(std::string_view spec);

/// "gravity=0.27,stiffness=0.15" (the nonzero terms; "" for an empty box).
std::string FormatModelBox(const ModelBox& box);

/// `model` with each term scaled by its factor (indexed by ModelTerm; 1: unchanged). Throws
/// std::invalid_argument for a factor that is not finite.
LpvModel ScaleModelTerms(const LpvModel& model, const std::array<double, kModelTerms>& factors);

/// The models at the box's corners: 2^k of them for k uncertain terms (the nominal model
/// alone for an empty box), each named "<model>@<term>=<factor>,...".
std::vector<LpvModel> ModelBoxVertices(const LpvModel& model, const ModelBox& box);

}  // namespace riderless::model
