#pragma once

/// @file
/// The forward speed v(t) of the simulated bicycle. The prototype has no traction: an
/// operator pushes it and lets it coast, so v(t) is an input of the simulation, not a state.
/// Every profile is piecewise-linear in time (a constant is one point, a coasting run two);
/// after the last point the speed holds. Its slope is checked against the design bound ρ on
/// |v̇| that the gain schedule assumes (the paper's ρ = 0.5 m/s²).

#include <cstddef>
#include <string>
#include <vector>

namespace riderless::plant {

/// The paper's bound on |v̇| (m/s²) for which the LPV controller is designed.
inline constexpr double kDefaultMaxAcceleration = 0.5;

/// One breakpoint of a piecewise-linear profile.
struct SpeedPoint {
  double t;  ///< s
  double v;  ///< m/s
};

class SpeedProfile {
 public:
  /// A profile through `points` (time strictly increasing, starting at t = 0, speeds ≥ 0,
  /// finite), with |v̇| ≤ max_acceleration on every segment. Throws std::invalid_argument
  /// naming `origin` and the offending point or segment (e.g. "segment 2 (t 1 → 1.5 s,
  /// v 1 → 2 m/s): |dv/dt| = 2 m/s² exceeds the design bound ρ = 0.5 m/s²").
  SpeedProfile(std::vector<SpeedPoint> points, double max_acceleration = kDefaultMaxAcceleration,
               const std::string& origin = "speed profile");

  /// Constant speed v.
  static SpeedProfile Constant(double v);
  /// Linear coasting from v0 to v1 over `duration`, then v1: the paper's released bicycle.
  static SpeedProfile Coasting(double v0, double v1, double duration,
                               double max_acceleration = kDefaultMaxAcceleration);
  /// A CSV file of "t,v" lines (s, m/s); an optional header line "t,v"; blank lines and lines
  /// starting with '#' ignored. Errors name the file and the line.
  static SpeedProfile FromCsvFile(const std::string& path,
                                  double max_acceleration = kDefaultMaxAcceleration);
  /// Limits of a profile file (plant/README.md, "Limits"): over them it is refused with
  /// std::invalid_argument naming the limit (file size, line count, line length of 256).
  static constexpr std::size_t kMaxSpeedProfileBytes = 4 << 20;
  static constexpr std::size_t kMaxSpeedProfileLines = 100000;
  /// Same, from text; `origin` names the source in errors.
  static SpeedProfile FromCsvText(const std::string& text, const std::string& origin,
                                  double max_acceleration = kDefaultMaxAcceleration);

  /// v(t) in m/s; held at the first/last value outside the points. **Real-time safe** (no
  /// allocation; O(1) amortised for increasing t).
  double At(double t) const;
  /// dv/dt at t (the slope of the segment containing t; 0 outside).
  double SlopeAt(double t) const;

  const std::vector<SpeedPoint>& points() const { return points_; }
  /// max |v̇| over the profile, m/s².
  double MaxAbsAcceleration() const;

 private:
  std::size_t SegmentFor(double t) const;

  std::vector<SpeedPoint> points_;
  // Last segment used (the simulator asks in time order). Makes At()/SlopeAt() unsafe to call
  // from two threads on one profile at once: each simulator owns its copy.
  mutable std::size_t hint_ = 0;
};

}  // namespace riderless::plant
