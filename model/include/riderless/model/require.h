#pragma once

/// @file
/// The one form of a refused parameter: what it is, the value given, what to give instead.

#include <sstream>
#include <stdexcept>
#include <string_view>

namespace riderless::model {

/// Throws std::invalid_argument "<owner><name> = <value>; expected <expected>" unless `ok`.
inline void Require(bool ok, std::string_view owner, std::string_view name, double value,
                    std::string_view expected) {
  if (ok) return;
  std::ostringstream os;
  os << owner << name << " = " << value << "; expected " << expected;
  throw std::invalid_argument(os.str());
}

}  // namespace riderless::model
