#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "riderless/gains/gain_schedule.h"

// RequireSameModel, apart from the parser it shares a message form with ("<source>: key
// '<key>': <found>; expected <expected>").

namespace riderless::gains {

void RequireSameModel(const GainSchedule& s, const model::LpvModel& bicycle,
                      const std::string& source, double tol) {
  if (s.model.SameAs(bicycle, tol)) return;
  std::ostringstream found, expected;
  found << "the schedule was designed for model '" << s.model.name() << "'";
  if (s.model.name() == bicycle.name()) {
    const std::pair<const char*, std::pair<const Matrix4*, const Matrix4*>> mats[] = {
        {"A0", {&s.model.A0(), &bicycle.A0()}},
        {"A1", {&s.model.A1(), &bicycle.A1()}},
        {"A2", {&s.model.A2(), &bicycle.A2()}}};
    bool named = false;
    for (const auto& [name, pair] : mats) {
      for (int i = 0; i < 4 && !named; ++i) {
        for (int j = 0; j < 4 && !named; ++j) {
          if (std::abs((*pair.first)(i, j) - (*pair.second)(i, j)) > tol) {
            found << " whose " << name << "(" << i << "," << j << ") = " << (*pair.first)(i, j)
                  << " differs from " << (*pair.second)(i, j);
            named = true;
          }
        }
      }
    }
    if (!named) found << " whose B or E differs";
  }
  expected << "a schedule designed for model '" << bicycle.name() << "' (same coefficients)";
  throw std::invalid_argument(source + ": key 'model': " + found.str() + "; expected " + expected.str());
}

}  // namespace riderless::gains
