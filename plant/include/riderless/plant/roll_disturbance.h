#pragma once

/// @file
/// Roll-torque disturbances T_φ(t) (a slap on the rear frame, a gust): rectangular pulses,
/// entering the model through its roll input E.

#include <string>
#include <vector>

namespace riderless::plant {

/// T_φ(t) = torque for t ∈ [t_start, t_start + duration).
struct RollTorquePulse {
  double t_start;   ///< s
  double duration;  ///< s, > 0
  double torque;    ///< N·m (negative: pushes the bicycle to lean left)
};

class RollDisturbance {
 public:
  RollDisturbance() = default;
  /// Throws std::invalid_argument naming `origin` and the pulse (1-based) if a value is not
  /// finite, t_start < 0 or duration ≤ 0.
  explicit RollDisturbance(std::vector<RollTorquePulse> pulses,
                           const std::string& origin = "roll disturbance");

  /// The mean of T_φ over [t0, t1): what a zero-order hold over that period must apply so that
  /// the angular impulse of every pulse is kept exactly, even for pulses shorter than, or not
  /// aligned with, a period. **Real-time safe.**
  double MeanOver(double t0, double t1) const;

  /// T_φ(t) itself.
  double At(double t) const;

  const std::vector<RollTorquePulse>& pulses() const { return pulses_; }

 private:
  std::vector<RollTorquePulse> pulses_;
};

}  // namespace riderless::plant
