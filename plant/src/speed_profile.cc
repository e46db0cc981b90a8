#include "riderless/plant/speed_profile.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "riderless/input/bounded_text.h"

namespace riderless::plant {
namespace {

[[noreturn]] void Fail(const std::string& origin, const std::string& what) {
  throw std::invalid_argument(origin + ": " + what);
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool ParseDouble(const std::string& text, double* out) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  std::size_t used = 0;
  try {
    *out = std::stod(t, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == t.size() && std::isfinite(*out);
}

}  // namespace

SpeedProfile::SpeedProfile(std::vector<SpeedPoint> points, double max_acceleration,
                           const std::string& origin)
    : points_(std::move(points)) {
  if (!(std::isfinite(max_acceleration) && max_acceleration > 0))
    Fail(origin, "the acceleration bound ρ = " + std::to_string(max_acceleration) +
                     " m/s²; expected a positive number");
  if (points_.empty()) Fail(origin, "no points; expected at least one (t, v) point");
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const SpeedPoint& p = points_[i];
    std::ostringstream where;
    where << "point " << i + 1 << " (t = " << p.t << " s, v = " << p.v << " m/s)";
    if (!std::isfinite(p.t) || !std::isfinite(p.v))
      Fail(origin, where.str() + ": expected finite numbers");
    if (p.v < 0) Fail(origin, where.str() + ": expected a speed ≥ 0 (the bicycle rolls forward)");
    if (i == 0 && p.t != 0.0) Fail(origin, where.str() + ": expected the first point at t = 0");
    if (i > 0 && !(p.t > points_[i - 1].t))
      Fail(origin, where.str() + ": expected times strictly increasing (previous t = " +
                       std::to_string(points_[i - 1].t) + " s)");
  }
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const SpeedPoint& a = points_[i];
    const SpeedPoint& b = points_[i + 1];
    const double slope = (b.v - a.v) / (b.t - a.t);
    if (std::abs(slope) > max_acceleration * (1.0 + 1e-12)) {
      std::ostringstream os;
      os << "segment " << i + 1 << " (t " << a.t << " → " << b.t << " s, v " << a.v << " → "
         << b.v << " m/s): |dv/dt| = " << std::abs(slope)
         << " m/s² exceeds the design bound ρ = " << max_acceleration
         << " m/s²; expected a gentler speed change (or raise max_accel_m_s2)";
      Fail(origin, os.str());
    }
  }
}

SpeedProfile SpeedProfile::Constant(double v) {
  return SpeedProfile({{0.0, v}}, kDefaultMaxAcceleration, "constant speed profile");
}

SpeedProfile SpeedProfile::Coasting(double v0, double v1, double duration,
                                    double max_acceleration) {
  if (!(std::isfinite(duration) && duration > 0))
    Fail("coasting speed profile", "duration " + std::to_string(duration) +
                                       " s; expected a positive number of seconds");
  return SpeedProfile({{0.0, v0}, {duration, v1}}, max_acceleration, "coasting speed profile");
}

SpeedProfile SpeedProfile::FromCsvText(const std::string& text, const std::string& origin,
                                       double max_acceleration) {
  std::vector<SpeedPoint> points;
  // Limits (plant/README.md, "Limits"): a point per line, 100 000 lines (1000 s at 10 ms).
  const auto lines = input::SplitBoundedLines(text, {kMaxSpeedProfileLines, 256}, origin,
                                              "speed profile of \"t,v\" lines");
  int number = 0;
  for (const std::string_view line : lines) {
    ++number;
    const std::string t = Trim(std::string(line));
    if (t.empty() || t[0] == '#') continue;
    if (points.empty() && (t == "t,v" || t == "t, v")) continue;  // header
    const auto comma = t.find(',');
    SpeedPoint p{};
    if (comma == std::string::npos || t.find(',', comma + 1) != std::string::npos ||
        !ParseDouble(t.substr(0, comma), &p.t) || !ParseDouble(t.substr(comma + 1), &p.v)) {
      Fail(origin, "line " + std::to_string(number) + " \"" + t +
                       "\": expected two numbers \"t,v\" (seconds, m/s)");
    }
    points.push_back(p);
  }
  if (points.empty()) Fail(origin, "no \"t,v\" lines; expected at least one point");
  return SpeedProfile(std::move(points), max_acceleration, origin);
}

SpeedProfile SpeedProfile::FromCsvFile(const std::string& path, double max_acceleration) {
  const std::string text = input::ReadBoundedFile(path, kMaxSpeedProfileBytes, "speed profile file");
  return FromCsvText(text, path, max_acceleration);
}

std::size_t SpeedProfile::SegmentFor(double t) const {
  // Segment i spans [points_[i].t, points_[i+1].t). Start from the hint and walk.
  std::size_t i = hint_ < points_.size() ? hint_ : 0;
  while (i > 0 && t < points_[i].t) --i;
  while (i + 1 < points_.size() && t >= points_[i + 1].t) ++i;
  hint_ = i;
  return i;
}

double SpeedProfile::At(double t) const {
  if (points_.size() == 1 || t <= points_.front().t) return points_.front().v;
  if (t >= points_.back().t) return points_.back().v;
  const std::size_t i = SegmentFor(t);
  const SpeedPoint& a = points_[i];
  const SpeedPoint& b = points_[i + 1];
  return a.v + (b.v - a.v) * (t - a.t) / (b.t - a.t);
}

double SpeedProfile::SlopeAt(double t) const {
  if (points_.size() == 1 || t < points_.front().t || t >= points_.back().t) return 0.0;
  const std::size_t i = SegmentFor(t);
  return (points_[i + 1].v - points_[i].v) / (points_[i + 1].t - points_[i].t);
}

double SpeedProfile::MaxAbsAcceleration() const {
  double out = 0.0;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i)
    out = std::max(out, std::abs((points_[i + 1].v - points_[i].v) / (points_[i + 1].t - points_[i].t)));
  return out;
}

}  // namespace riderless::plant
