#pragma once

/// @file
/// One way to name a bicycle everywhere (plant, gains, tools): a model spec.
///   "paper"      the paper's prototype, PaperPrototype()
///   "benchmark"  the Whipple–Carvallo benchmark bicycle, WhippleModel(BenchmarkParameters())
///   anything else: a path to a bicycle parameter file (JSON, format in model/README.md)

#include <cstddef>
#include <string>

#include "riderless/model/lpv_model.h"
#include "riderless/model/whipple.h"

namespace riderless::model {

/// A parameter file's content: the parameters and the bicycle's name.
struct BicycleFile {
  std::string name;  ///< the file's "name" key, else the file name without directory/extension
  WhippleParameters parameters;
};

/// Parses a bicycle parameter file's text. `origin` (usually the path) starts every error
/// message. Throws std::invalid_argument naming origin, the key and what was expected: not
/// JSON, not an object, a missing key, an unknown key, a non-number, a non-positive mass,
/// radius or wheelbase, an impossible inertia.
/// The largest parameter file accepted (model/README.md, "Limits"); also nesting depth 8,
/// 256 keys, strings of 4096 bytes. Over any, std::invalid_argument names the limit.
inline constexpr std::size_t kMaxBicycleFileBytes = 64 * 1024;

BicycleFile ParseBicycleFile(const std::string& json_text, const std::string& origin);

/// Reads and parses a bicycle parameter file. Throws std::runtime_error if the file cannot be
/// read, std::invalid_argument as ParseBicycleFile.
BicycleFile LoadBicycleFile(const std::string& path);

/// Writes `parameters` as a parameter file's JSON text (2-space indented, full precision).
std::string BicycleFileText(const std::string& name, const WhippleParameters& parameters);

/// The model named by `spec` ("paper", "benchmark" or a parameter-file path). The returned
/// model's name() is "paper", "benchmark" or the file's name; source() says where it came from.
LpvModel LoadModel(const std::string& spec);

}  // namespace riderless::model
