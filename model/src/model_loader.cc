#include "riderless/model/model_loader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"

namespace riderless::model {
namespace {

using nlohmann::json;

struct Field {
  const char* key;
  double WhippleParameters::*member;
  const char* meaning;
};

// Every parameter, in the benchmark's order. The keys are the WhippleParameters names.
constexpr Field kFields[] = {
    {"w", &WhippleParameters::w, "wheelbase in m"},
    {"c", &WhippleParameters::c, "trail in m"},
    {"lambda", &WhippleParameters::lambda, "steer axis tilt in rad"},
    {"g", &WhippleParameters::g, "gravity in m/s^2"},
    {"rR", &WhippleParameters::rR, "rear wheel radius in m"},
    {"mR", &WhippleParameters::mR, "rear wheel mass in kg"},
    {"IRxx", &WhippleParameters::IRxx, "rear wheel inertia about a diameter in kg m^2"},
    {"IRyy", &WhippleParameters::IRyy, "rear wheel inertia about the axle in kg m^2"},
    {"xB", &WhippleParameters::xB, "rear body centre of mass x in m"},
    {"zB", &WhippleParameters::zB, "rear body centre of mass z in m (negative: up)"},
    {"mB", &WhippleParameters::mB, "rear body mass in kg"},
    {"IBxx", &WhippleParameters::IBxx, "rear body inertia in kg m^2"},
    {"IByy", &WhippleParameters::IByy, "rear body inertia in kg m^2"},
    {"IBzz", &WhippleParameters::IBzz, "rear body inertia in kg m^2"},
    {"IBxz", &WhippleParameters::IBxz, "rear body product of inertia in kg m^2"},
    {"xH", &WhippleParameters::xH, "front fork centre of mass x in m"},
    {"zH", &WhippleParameters::zH, "front fork centre of mass z in m (negative: up)"},
    {"mH", &WhippleParameters::mH, "front fork mass in kg"},
    {"IHxx", &WhippleParameters::IHxx, "front fork inertia in kg m^2"},
    {"IHyy", &WhippleParameters::IHyy, "front fork inertia in kg m^2"},
    {"IHzz", &WhippleParameters::IHzz, "front fork inertia in kg m^2"},
    {"IHxz", &WhippleParameters::IHxz, "front fork product of inertia in kg m^2"},
    {"rF", &WhippleParameters::rF, "front wheel radius in m"},
    {"mF", &WhippleParameters::mF, "front wheel mass in kg"},
    {"IFxx", &WhippleParameters::IFxx, "front wheel inertia about a diameter in kg m^2"},
    {"IFyy", &WhippleParameters::IFyy, "front wheel inertia about the axle in kg m^2"},
};

[[noreturn]] void Fail(const std::string& origin, const std::string& what) {
  throw std::invalid_argument(origin + ": " + what);
}

std::string StemOf(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

}  // namespace

BicycleFile ParseBicycleFile(const std::string& json_text, const std::string& origin) {
  // Shape first (model/README.md, "Limits"): the format is one flat object of about 30 keys.
  input::CheckJsonLimits(json_text,
                         {.max_bytes = kMaxBicycleFileBytes,
                          .max_depth = 8,
                          .max_array_length = 1024,
                          .max_object_members = 256,
                          .max_string_length = 4096},
                         origin, "a bicycle parameter file within its limits, see model/README.md");
  const json doc = input::ParseJson<json>(
      json_text, origin, "a bicycle parameter file, see model/README.md");
  if (!doc.is_object()) {
    Fail(origin, std::string("the top level is a JSON ") + doc.type_name() +
                     "; expected an object with the keys w, c, lambda, g, rR, mR, ...");
  }
  BicycleFile out;
  out.name = StemOf(origin);
  out.parameters = WhippleParameters{};
  for (const auto& [key, value] : doc.items()) {
    if (key == "name") {
      if (!value.is_string() || value.get<std::string>().empty())
        Fail(origin, "key 'name': expected a non-empty string");
      out.name = value.get<std::string>();
      continue;
    }
    if (key == "description" || key.starts_with("_")) continue;  // comments
    bool known = false;
    for (const Field& f : kFields) known = known || key == f.key;
    if (!known) {
      std::string keys;
      for (const Field& f : kFields) keys += std::string(keys.empty() ? "" : ", ") + f.key;
      Fail(origin, "unknown key '" + key + "'; expected only name, description, keys starting "
                   "with '_' (comments) and the parameters " + keys);
    }
  }
  for (const Field& f : kFields) {
    const auto it = doc.find(f.key);
    if (it == doc.end())
      Fail(origin, std::string("missing key '") + f.key + "' (" + f.meaning + ")");
    if (!it->is_number())
      Fail(origin, std::string("key '") + f.key + "' is a JSON " + it->type_name() +
                       " (" + input::Describe(*it) + "); expected a number, the " + f.meaning);
    const double value = it->get<double>();
    if (!std::isfinite(value))
      Fail(origin, std::string("key '") + f.key + "': expected a finite number");
    out.parameters.*(f.member) = value;
  }
  try {
    (void)ComputeMCK(out.parameters);  // the physical checks, with the parameter named
  } catch (const std::invalid_argument& e) {
    Fail(origin, e.what());
  }
  return out;
}

BicycleFile LoadBicycleFile(const std::string& path) {
  std::string text;
  try {
    text = input::ReadBoundedFile(path, kMaxBicycleFileBytes, "bicycle parameter file");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + " (expected a readable JSON file, or the "
                             "model name 'paper' or 'benchmark')");
  }
  return ParseBicycleFile(text, path);
}

std::string BicycleFileText(const std::string& name, const WhippleParameters& parameters) {
  // nlohmann's ordered_json keeps the benchmark's order, which reads better than sorted keys.
  nlohmann::ordered_json doc;
  doc["name"] = name;
  for (const Field& f : kFields) doc[f.key] = parameters.*(f.member);
  return doc.dump(2) + "\n";
}

LpvModel LoadModel(const std::string& spec) {
  if (spec == "paper") return PaperPrototype();
  if (spec == "benchmark") {
    return WhippleModel(BenchmarkParameters(), "benchmark",
                        "Meijaard et al. 2007 benchmark bicycle, Appendix A formulas");
  }
  const BicycleFile file = LoadBicycleFile(spec);
  return WhippleModel(file.parameters, file.name, "Whipple-Carvallo model from " + spec);
}

}  // namespace riderless::model
