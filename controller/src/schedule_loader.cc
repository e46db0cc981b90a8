#include "riderless/controller/schedule_loader.h"

#include <cmath>
#include <exception>
#include <sstream>

#include "riderless/gains/gain_schedule.h"

namespace riderless::controller {

ScheduleLoader::ScheduleLoader(model::LpvModel model, gains::CheckOptions check)
    : model_(std::move(model)), check_(check) {}

LoadResult ScheduleLoader::Load(std::string_view document, const std::string& source,
                                const std::optional<PlantFacts>& plant) const {
  LoadResult r;
  gains::GainSchedule s;
  try {
    s = gains::ParseGainSchedule(document, source);
  } catch (const std::exception& e) {
    r.reason = e.what();
    return r;
  }
  r.schedule_id = s.schedule_id;
  auto reject = [&](const std::string& why) {
    r.reason = source + ": schedule '" + s.schedule_id + "': " + why;
    return std::move(r);
  };
  if (!s.model.SameAs(model_)) {
    return reject("designed for model '" + s.model.name() + "', not for this controller's '" +
                  model_.name() + "' (coefficients differ); design one with riderless-synth --model");
  }
  if (plant.has_value()) {
    if (plant->model_name != model_.name()) {
      return reject("the plant reports model '" + plant->model_name + "', the schedule is for '" +
                    model_.name() + "'");
    }
    if (!(std::abs(plant->actuator_limit - s.design.actuator_limit) <= 1e-9)) {  // NaN too
      std::ostringstream m;
      m << "designed for an actuator limit of " << s.design.actuator_limit
        << " N·m, the plant's is " << plant->actuator_limit << " N·m";
      return reject(m.str());
    }
  }
  gains::CheckReport check;
  try {
    check = gains::CheckSchedule(s, model_, check_);
  } catch (const std::exception& e) {
    return reject(std::string("check failed to run: ") + e.what());
  }
  // The schedule claims its certified range; every failing fine speed must lie outside it.
  const double lo = s.certified_range[0], hi = s.certified_range[1];
  for (const auto& [a, b] : check.failing) {
    if (b >= lo && a <= hi) {
      return reject("closed loop outside the design region at " +
                    gains::FormatRanges({{std::max(a, lo), std::min(b, hi)}}) +
                    " m/s, inside its certified range " + gains::FormatRanges({{lo, hi}}) +
                    " (run riderless-gains check)");
    }
  }
  // ... and every segment inside it must be proved, not only sampled (issue 30).
  for (const auto& sp : check.proof.segments) {
    if (!sp.proved && sp.v_hi > lo && sp.v_lo < hi) {
      return reject("design conditions not proved between the grid points on segment " +
                    std::to_string(sp.segment) + " " + gains::FormatRanges({{sp.v_lo, sp.v_hi}}) +
                    " (" + sp.failed + "), inside its certified range " +
                    gains::FormatRanges({{lo, hi}}) + " (run riderless-gains check)");
    }
  }
  try {
    r.schedule = std::make_unique<ActiveSchedule>(s, s.design.actuator_limit);
  } catch (const std::exception& e) {
    return reject(e.what());
  }
  return r;
}

}  // namespace riderless::controller
