#include "riderless/gains/gain_schedule_evaluator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace riderless::gains {

GainScheduleEvaluator::GainScheduleEvaluator(const GainSchedule& schedule)
    : interpolation_(schedule.interpolation),
      speeds_(schedule.speeds),
      y_(schedule.Y),
      kbar_(schedule.Kbar),
      k_(schedule.K),
      lo_(schedule.certified_range[0]),
      hi_(schedule.certified_range[1]) {
  const std::size_t n = speeds_.size();
  if (n < 2 || y_.size() != n || kbar_.size() != n || k_.size() != n || !(lo_ <= hi_)) {
    throw std::invalid_argument(
        "GainScheduleEvaluator: schedule '" + schedule.schedule_id +
        "' is inconsistent (expected at least 2 speeds, one K, Y, Kbar per speed, lo <= hi)");
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (!(speeds_[i] > speeds_[i - 1])) {
      throw std::invalid_argument("GainScheduleEvaluator: speeds of schedule '" +
                                  schedule.schedule_id + "' are not strictly increasing");
    }
  }
  if (!schedule.held.empty()) {
    held_count_ = static_cast<int>(schedule.held.front().size());
    if (schedule.held.size() != n || held_count_ < 1 ||
        held_count_ > static_cast<int>(kMaxHeldInputs)) {
      throw std::invalid_argument("GainScheduleEvaluator: held gains of schedule '" +
                                  schedule.schedule_id + "' are inconsistent");
    }
    for (const std::vector<double>& row : schedule.held) {
      if (static_cast<int>(row.size()) != held_count_) {
        throw std::invalid_argument("GainScheduleEvaluator: held gains of schedule '" +
                                    schedule.schedule_id + "' differ in length");
      }
      held_.emplace_back();
      held_.back().fill(0.0);
      std::copy(row.begin(), row.end(), held_.back().begin());
    }
  }
  const double h = (speeds_.back() - speeds_.front()) / static_cast<double>(n - 1);
  uniform_ = true;
  for (std::size_t i = 0; i < n; ++i) {
    const double expected = speeds_.front() + h * static_cast<double>(i);
    if (std::abs(speeds_[i] - expected) > 1e-9 * h) uniform_ = false;
  }
  inv_h_ = 1.0 / h;
}

int GainScheduleEvaluator::Segment(double v) const noexcept {
  const int last = static_cast<int>(speeds_.size()) - 2;
  int j;
  if (uniform_) {
    j = static_cast<int>((v - speeds_.front()) * inv_h_);
    j = std::clamp(j, 0, last);
    // Rounding can put v one segment off near a grid point.
    if (j > 0 && v < speeds_[j]) --j;
    if (j < last && v > speeds_[j + 1]) ++j;
  } else {
    const auto it = std::upper_bound(speeds_.begin(), speeds_.end(), v);
    j = std::clamp(static_cast<int>(it - speeds_.begin()) - 1, 0, last);
  }
  return j;
}

void GainScheduleEvaluator::Interpolants(double v, Matrix4* y, RowVector4* kbar) const noexcept {
  if (!(v >= speeds_.front())) v = speeds_.front();  // NaN too
  if (v > speeds_.back()) v = speeds_.back();
  const int j = Segment(v);
  const double t = (v - speeds_[j]) / (speeds_[j + 1] - speeds_[j]);
  *y = (1.0 - t) * y_[j] + t * y_[j + 1];
  if (interpolation_ == Interpolation::kPaper) {
    *kbar = (1.0 - t) * kbar_[j] + t * kbar_[j + 1];
  } else {
    *kbar = ((1.0 - t) * k_[j] + t * k_[j + 1]) * (*y);
  }
}

Matrix4 GainScheduleEvaluator::YSlope(double v) const noexcept {
  if (!(v >= speeds_.front())) v = speeds_.front();
  if (v > speeds_.back()) v = speeds_.back();
  const int j = Segment(v);
  return (y_[j + 1] - y_[j]) / (speeds_[j + 1] - speeds_[j]);
}

GainAt GainScheduleEvaluator::EvaluateClamped(double v, double lo, double hi) const noexcept {
  GainAt out;
  out.clamped = false;
  if (!(v >= lo)) {  // below, or NaN
    out.clamped = true;
    v = lo;
  } else if (v > hi) {
    out.clamped = true;
    v = hi;
  }
  out.v_used = v;
  const int j = Segment(v);
  const double t = (v - speeds_[j]) / (speeds_[j + 1] - speeds_[j]);
  if (interpolation_ == Interpolation::kPaper) {
    const Matrix4 y = (1.0 - t) * y_[j] + t * y_[j + 1];
    const Vector4 kbar = ((1.0 - t) * kbar_[j] + t * kbar_[j + 1]).transpose();
    // Y(v) is SPD (a convex combination of SPD matrices): Cholesky always succeeds.
    const Eigen::LLT<Matrix4> llt(y);
    out.K = llt.solve(kbar).transpose();  // K = K̄·Y⁻¹, Y symmetric
  } else {
    out.K = (1.0 - t) * k_[j] + t * k_[j + 1];
  }
  return out;
}

int GainScheduleEvaluator::EvaluateHeld(double v,
                                        std::array<double, kMaxHeldInputs>* held) const noexcept {
  return EvaluateHeldClamped(v, lo_, hi_, held);
}

int GainScheduleEvaluator::EvaluateHeldOnGrid(double v,
                                              std::array<double, kMaxHeldInputs>* held) const noexcept {
  return EvaluateHeldClamped(v, speeds_.front(), speeds_.back(), held);
}

int GainScheduleEvaluator::EvaluateHeldClamped(double v, double lo, double hi,
                                               std::array<double, kMaxHeldInputs>* held) const noexcept {
  if (held_count_ == 0) return 0;
  if (!(v >= lo)) v = lo;  // below, or NaN: as Evaluate clamps
  if (v > hi) v = hi;
  const int j = Segment(v);
  const double t = (v - speeds_[j]) / (speeds_[j + 1] - speeds_[j]);
  for (int i = 0; i < held_count_; ++i) (*held)[i] = (1.0 - t) * held_[j][i] + t * held_[j + 1][i];
  return held_count_;
}

GainAt GainScheduleEvaluator::Evaluate(double v) const noexcept {
  return EvaluateClamped(v, lo_, hi_);
}

GainAt GainScheduleEvaluator::EvaluateOnGrid(double v) const noexcept {
  return EvaluateClamped(v, speeds_.front(), speeds_.back());
}

}  // namespace riderless::gains
