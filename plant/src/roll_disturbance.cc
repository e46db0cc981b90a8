#include "riderless/plant/roll_disturbance.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace riderless::plant {

RollDisturbance::RollDisturbance(std::vector<RollTorquePulse> pulses, const std::string& origin)
    : pulses_(std::move(pulses)) {
  for (std::size_t i = 0; i < pulses_.size(); ++i) {
    const RollTorquePulse& p = pulses_[i];
    std::ostringstream where;
    where << origin << ": disturbance " << i + 1 << " (t_start = " << p.t_start
          << " s, duration = " << p.duration << " s, torque = " << p.torque << " N·m): ";
    if (!std::isfinite(p.t_start) || !std::isfinite(p.duration) || !std::isfinite(p.torque))
      throw std::invalid_argument(where.str() + "expected finite numbers");
    if (p.t_start < 0) throw std::invalid_argument(where.str() + "expected t_start ≥ 0");
    if (!(p.duration > 0)) throw std::invalid_argument(where.str() + "expected duration > 0");
  }
}

double RollDisturbance::MeanOver(double t0, double t1) const {
  if (!(t1 > t0)) return At(t0);
  double impulse = 0.0;
  for (const RollTorquePulse& p : pulses_) {
    const double overlap = std::min(t1, p.t_start + p.duration) - std::max(t0, p.t_start);
    if (overlap > 0) impulse += p.torque * overlap;
  }
  return impulse / (t1 - t0);
}

double RollDisturbance::At(double t) const {
  double out = 0.0;
  for (const RollTorquePulse& p : pulses_)
    if (t >= p.t_start && t < p.t_start + p.duration) out += p.torque;
  return out;
}

}  // namespace riderless::plant
