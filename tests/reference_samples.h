#pragma once

// Reference samples for the cross-vendor tests, from the one description of each message
// (Fields<T>::kAll, generated from the IDL): every field of every topic gets a value that
// depends on the sample's index and on the field's place, so a field that is swapped,
// truncated, mis-decoded or not carried at all shows up — including a field added to the
// IDL tomorrow, with no line here.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "riderless/bus/messages.h"

namespace riderless::bus::testing_samples {

inline constexpr int kFirstBicycle = 100;  // sample i is bicycle kFirstBicycle + i

template <typename T>
void Fill(T& v, int i, int field, std::string_view name) {
  if constexpr (std::is_same_v<T, bool>) {
    v = (i + field) % 2 == 1;
  } else if constexpr (std::is_enum_v<T>) {
    v = static_cast<T>((i + field) % EnumCount<T>::value);
  } else if constexpr (std::is_floating_point_v<T>) {
    v = static_cast<T>((i + 1) * 1.0e-3 * std::pow(-1.7, field));
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    // Negative and beyond 32 bits where the type allows: a sign or width error shows.
    v = static_cast<T>(-(std::numeric_limits<T>::max() / 3) - 1000 * field - i);
  } else if constexpr (std::is_integral_v<T>) {
    v = static_cast<T>(std::numeric_limits<T>::max() / 5 * 3 + 1000u * field + i);
  } else if constexpr (std::is_same_v<T, std::string>) {
    // About the size of a real gain schedule file (N = 100 design points), so that both
    // vendors fragment it on the wire.
    v = "{\"" + std::string(name) + "\": " + std::to_string(i) + ", \"K\": [";
    for (int k = 0; k < 3000; ++k) v += std::to_string(k * 0.001 * (i + 1)) + (k + 1 < 3000 ? ", " : "");
    v += "]}";
  } else {
    // A bounded string filled to its bound exactly: one character too many or too few shows.
    std::string s = std::string(name) + "-" + std::to_string(i) + "-";
    while (s.size() < T::capacity()) s += static_cast<char>('a' + (s.size() + field) % 26);
    s.resize(T::capacity());
    v = s;
  }
}

/// The key (bicycle_id) tells the samples apart; every other field is Fill'ed.
template <typename T>
void FillField(T& v, bool key, int i, int field, std::string_view name) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (key) {
      v = static_cast<T>(kFirstBicycle + i);
      return;
    }
  }
  Fill(v, i, field, name);
}

template <typename T>
T Reference(int i) {
  T sample;
  int field = 0;
  std::apply([&](const auto&... f) { (FillField(sample.*f.member, f.key, i, field++, f.name), ...); },
             Fields<T>::kAll);
  return sample;
}
template <typename T>
int IndexOf(const T& sample) {
  return static_cast<int>(sample.bicycle_id) - kFirstBicycle;
}

/// The names of every field of T, in IDL order.
template <typename T>
std::vector<std::string> FieldNames() {
  std::vector<std::string> out;
  std::apply([&](const auto&... f) { (out.emplace_back(f.name), ...); }, Fields<T>::kAll);
  return out;
}

/// The names of the fields in which `a` and `b` differ (empty: equal).
template <typename T>
std::vector<std::string> DifferingFields(const T& a, const T& b) {
  std::vector<std::string> out;
  const auto check = [&](const auto& f) {
    if (!(a.*f.member == b.*f.member)) out.emplace_back(f.name);
  };
  std::apply([&](const auto&... f) { (check(f), ...); }, Fields<T>::kAll);
  return out;
}

}  // namespace riderless::bus::testing_samples
