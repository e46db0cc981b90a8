#include "riderless/model/model_box.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <stdexcept>

namespace riderless::model {
namespace {

constexpr const char* kForm = "TERM=W[,TERM=W...] with TERM gravity, damping, stiffness or input "
                              "and 0 <= W < 0.5 (e.g. gravity=0.27,stiffness=0.15)";

[[noreturn]] void Refuse(std::string_view spec, const std::string& why) {
  throw std::invalid_argument("model box '" + std::string(spec) + "': " + why + "; expected " + kForm);
}

}  // namespace

const char* ToString(ModelTerm term) {
  switch (term) {
    case ModelTerm::kGravity: return "gravity";
    case ModelTerm::kDamping: return "damping";
    case ModelTerm::kStiffness: return "stiffness";
    case ModelTerm::kInput: return "input";
  }
  return "?";
}

std::optional<ModelTerm> ParseModelTerm(std::string_view name) {
  for (int t = 0; t < kModelTerms; ++t) {
    if (name == ToString(static_cast<ModelTerm>(t))) return static_cast<ModelTerm>(t);
  }
  return std::nullopt;
}

bool ModelBox::empty() const {
  for (const double w : half_width) {
    if (w != 0.0) return false;
  }
  return true;
}

ModelBox ParseModelBox(std::string_view spec) {
  ModelBox box;
  std::array<bool, kModelTerms> seen{};
  std::string_view rest = spec;
  while (!rest.empty()) {
    const size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    if (comma != std::string_view::npos && rest.empty()) Refuse(spec, "a trailing comma");
    if (item.empty()) Refuse(spec, "an empty item");
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos) Refuse(spec, "'" + std::string(item) + "' has no '='");
    const std::string_view name = item.substr(0, eq);
    const std::optional<ModelTerm> parsed = ParseModelTerm(name);
    if (!parsed) Refuse(spec, "no term called '" + std::string(name) + "'");
    const int term = static_cast<int>(*parsed);
    if (seen[term]) Refuse(spec, "'" + std::string(name) + "' twice");
    seen[term] = true;
    const std::string value(item.substr(eq + 1));
    // from_chars: plain decimal only (no spaces, sign, hex or locale), the whole value.
    double w = NAN;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), w);
    if (value.empty() || ec != std::errc() || end != value.data() + value.size() || !std::isfinite(w) ||
        w < 0 || w >= kMaxModelBoxHalfWidth) {
      Refuse(spec, std::string(name) + "'s half-width '" + value + "'");
    }
    box.half_width[term] = w;
  }
  return box;
}

std::string FormatModelBox(const ModelBox& box) {
  std::string out;
  for (int t = 0; t < kModelTerms; ++t) {
    if (box.half_width[t] == 0.0) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s=%g", out.empty() ? "" : ",",
                  ToString(static_cast<ModelTerm>(t)), box.half_width[t]);
    out += buf;
  }
  return out;
}

LpvModel ScaleModelTerms(const LpvModel& model, const std::array<double, kModelTerms>& f) {
  for (const double x : f) {
    if (!std::isfinite(x)) throw std::invalid_argument("ScaleModelTerms: a factor is not finite");
  }
  Matrix4 a0 = model.A0(), a1 = model.A1(), a2 = model.A2();
  a0.bottomLeftCorner<2, 2>() *= f[static_cast<int>(ModelTerm::kGravity)];
  a1.bottomRightCorner<2, 2>() *= f[static_cast<int>(ModelTerm::kDamping)];
  a2.bottomLeftCorner<2, 2>() *= f[static_cast<int>(ModelTerm::kStiffness)];
  const Vector4 b = model.B() * f[static_cast<int>(ModelTerm::kInput)];
  std::string name = model.name() + "@";
  for (int t = 0; t < kModelTerms; ++t) {
    if (f[t] == 1.0) continue;
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%s=%g", name.back() == '@' ? "" : ",",
                  ToString(static_cast<ModelTerm>(t)), f[t]);
    name += buf;
  }
  if (name.back() == '@') name.pop_back();
  return LpvModel(name, a0, a1, a2, b, model.E(), model.source());
}

std::vector<LpvModel> ModelBoxVertices(const LpvModel& model, const ModelBox& box) {
  std::vector<int> uncertain;
  for (int t = 0; t < kModelTerms; ++t) {
    if (box.half_width[t] != 0.0) uncertain.push_back(t);
  }
  std::vector<LpvModel> out;
  for (unsigned corner = 0; corner < (1u << uncertain.size()); ++corner) {
    std::array<double, kModelTerms> f{1.0, 1.0, 1.0, 1.0};
    for (size_t i = 0; i < uncertain.size(); ++i) {
      const double w = box.half_width[uncertain[i]];
      f[uncertain[i]] = (corner >> i) & 1u ? 1.0 + w : 1.0 - w;
    }
    out.push_back(ScaleModelTerms(model, f));
  }
  return out;
}

}  // namespace riderless::model
