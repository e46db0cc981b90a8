#include "riderless/gains/gain_schedule.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"

namespace riderless::gains {
namespace {

using Json = nlohmann::ordered_json;

// --- Messages -------------------------------------------------------------------------

[[noreturn]] void Fail(const std::string& source, const std::string& key, const std::string& found,
                       const std::string& expected) {
  std::ostringstream os;
  os << source << ": key '" << key << "': " << found << "; expected " << expected;
  throw std::invalid_argument(os.str());
}

std::string Describe(const Json& j) { return input::Describe(j); }

// The shape a schedule may have (gains/README.md, "Limits"). The format itself needs depth 4
// (document → Y → a matrix → a row) and 21 design keys; the paper's grid is 101 speeds in
// 66 KB, so 1024 speeds (about 680 KB) fit in 1 MiB with room for indentation and words.
constexpr input::JsonLimits kLimits{.max_bytes = kMaxGainScheduleBytes,
                                    .max_depth = 8,
                                    .max_array_length = kMaxGainScheduleSpeeds,
                                    .max_object_members = 64,
                                    .max_string_length = 4096};

std::string Expected() {
  return "a gain schedule (" + std::string(kGainScheduleFormat) + ") of at most " +
         std::to_string(kLimits.max_bytes) + " bytes, " + std::to_string(kLimits.max_array_length) +
         " speeds, nesting depth " + std::to_string(kLimits.max_depth) + " and strings of " +
         std::to_string(kLimits.max_string_length) + " bytes (gains/README.md, Limits)";
}

// --- A SAX front end that remembers where in the document an error happened -----------
// nlohmann's DOM parser reports an overflowing literal (1e999) without saying where; this
// handler builds the same DOM while tracking the key path, so the message can name it.

class PathTrackingSax {
 public:
  explicit PathTrackingSax(Json& root) : dom_(root, false) {}

  bool null() { return Value(dom_.null()); }
  bool boolean(bool b) { return Value(dom_.boolean(b)); }
  bool number_integer(Json::number_integer_t v) { return Value(dom_.number_integer(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return Value(dom_.number_unsigned(v)); }
  bool number_float(Json::number_float_t v, const Json::string_t& s) {
    return Value(dom_.number_float(v, s));
  }
  bool string(Json::string_t& s) { return Value(dom_.string(s)); }
  bool binary(Json::binary_t& b) { return Value(dom_.binary(b)); }
  bool start_object(std::size_t n) {
    levels_.push_back({false, {}, 0});
    return dom_.start_object(n);
  }
  bool key(Json::string_t& k) {
    levels_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    levels_.pop_back();
    return Value(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    levels_.push_back({true, {}, 0});
    return dom_.start_array(n);
  }
  bool end_array() {
    levels_.pop_back();
    return Value(dom_.end_array());
  }
  bool parse_error(std::size_t position, const std::string& /*token*/,
                   const nlohmann::detail::exception& ex) {
    position_ = position;
    what_ = ex.what();
    path_ = Path();
    return false;
  }

  const std::string& what() const { return what_; }
  const std::string& path() const { return path_; }
  std::size_t position() const { return position_; }

 private:
  struct Level {
    bool array;
    std::string key;
    std::size_t index;
  };
  bool Value(bool ok) {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return ok;
  }
  std::string Path() const {
    std::string p;
    for (const Level& l : levels_) {
      if (l.array) {
        p += "[" + std::to_string(l.index) + "]";
      } else if (!l.key.empty()) {
        p += (p.empty() ? "" : ".") + l.key;
      }
    }
    return p.empty() ? "(document)" : p;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  std::vector<Level> levels_;
  std::string what_, path_;
  std::size_t position_ = 0;
};

// --- Typed readers ---------------------------------------------------------------------

struct Reader {
  const std::string& source;

  const Json& Member(const Json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) Fail(source, path, "found " + Describe(object), "an object");
    const auto it = object.find(key);
    const std::string full = path.empty() ? key : path + "." + key;
    if (it == object.end()) Fail(source, full, "missing", "it to be present");
    return *it;
  }

  double Number(const Json& j, const std::string& path) const {
    // Beyond 1e12 no coefficient of a bicycle or its gains means anything, and products of
    // such numbers in the checks (4x4 solves, eigenvalues) could overflow to inf or NaN.
    if (!j.is_number()) Fail(source, path, "found " + Describe(j), "a finite number");
    const double v = j.get<double>();
    if (!(std::abs(v) <= 1e12)) {
      Fail(source, path, "found " + Describe(j), "a finite number of magnitude at most 1e12");
    }
    return v;
  }

  double PositiveNumber(const Json& j, const std::string& path) const {
    const double v = Number(j, path);
    if (!(v > 0.0)) Fail(source, path, "found " + Describe(j), "a number > 0");
    return v;
  }

  std::string String(const Json& j, const std::string& path) const {
    if (!j.is_string()) Fail(source, path, "found " + Describe(j), "a string");
    return j.get<std::string>();
  }

  int Integer(const Json& j, const std::string& path) const {
    if (!j.is_number_integer() || j.get<std::int64_t>() < -1'000'000'000 ||
        j.get<std::int64_t>() > 1'000'000'000 ||
        (j.is_number_unsigned() && j.get<std::uint64_t>() > 1'000'000'000)) {
      Fail(source, path, "found " + Describe(j), "an integer of magnitude at most 1e9");
    }
    return j.get<int>();
  }

  const Json& Array(const Json& j, const std::string& path, std::size_t size,
                    const char* what) const {
    if (!j.is_array() || (size != 0 && j.size() != size)) {
      std::ostringstream expected;
      if (size != 0) {
        expected << "an array of " << size << " " << what;
      } else {
        expected << "an array of " << what;
      }
      Fail(source, path,
           j.is_array() ? "found an array of " + std::to_string(j.size()) + " elements"
                        : "found " + Describe(j),
           expected.str());
    }
    return j;
  }

  RowVector4 Row4(const Json& j, const std::string& path) const {
    Array(j, path, 4, "numbers");
    RowVector4 r;
    for (int i = 0; i < 4; ++i) r(i) = Number(j[i], path + "[" + std::to_string(i) + "]");
    return r;
  }

  Matrix4 Mat4(const Json& j, const std::string& path) const {
    Array(j, path, 4, "rows of 4 numbers");
    Matrix4 m;
    for (int i = 0; i < 4; ++i) m.row(i) = Row4(j[i], path + "[" + std::to_string(i) + "]");
    return m;
  }
};

Json ToJson(const RowVector4& r) { return Json::array({r(0), r(1), r(2), r(3)}); }
Json ToJson(const Vector4& r) { return Json::array({r(0), r(1), r(2), r(3)}); }
Json ToJson(const Matrix4& m) {
  Json a = Json::array();
  for (int i = 0; i < 4; ++i) a.push_back(ToJson(RowVector4(m.row(i))));
  return a;
}

// design.model_box: {"gravity": w, "damping": w, "stiffness": w, "input": w}, any subset, each
// 0 <= w < 0.5 (issue 29's parameter boxes).
model::ModelBox ReadModelBox(const Reader& r, const Json& j, const std::string& source) {
  if (!j.is_object()) Fail(source, "design.model_box", "found " + Describe(j), "an object of terms");
  model::ModelBox box;
  for (const auto& [name, value] : j.items()) {
    const std::optional<model::ModelTerm> term = model::ParseModelTerm(name);
    const std::string path = "design.model_box." + name;
    if (!term) Fail(source, path, "an unknown term", "gravity, damping, stiffness or input");
    const double w = r.Number(value, path);
    if (!(w >= 0 && w < model::kMaxModelBoxHalfWidth)) {
      Fail(source, path, "found " + std::to_string(w), "a relative half-width in [0, 0.5)");
    }
    box[*term] = w;
  }
  return box;
}

Json ToJsonUnchecked(const GainSchedule& s) {
  const DesignParameters& d = s.design;
  Json j;
  j["format"] = std::string(kGainScheduleFormat);
  j["schedule_id"] = s.schedule_id;
  j["label"] = s.label;
  j["design"] = {{"v_min", d.v_min},
                 {"v_max", d.v_max},
                 {"grid_intervals", d.grid_intervals},
                 {"rho", d.rho},
                 {"zeta", d.zeta},
                 {"omega_n", d.omega_n},
                 {"disk_radius", d.disk_radius},
                 {"actuator_limit", d.actuator_limit},
                 {"margin", d.margin},
                 {"y_max", d.y_max},
                 {"trace_weight", d.trace_weight},
                 {"two_sided_rate", d.two_sided_rate},
                 {"segment_conditions", d.segment_conditions},
                 {"decay_rate", d.decay_rate},
                 {"speed_error", d.speed_error},
                 {"state_scale", d.state_scale},
                 {"objective", d.objective},
                 {"solver", d.solver},
                 {"status", d.status},
                 {"iterations", d.iterations},
                 {"solve_time_s", d.solve_time_s},
                 {"refinements", d.refinements}};
  if (d.delay_ms > 0) j["design"]["delay_ms"] = d.delay_ms;  // issue 26; absent: a plain design
  if (!d.model_box.empty()) {  // issue 29; written only for a box, so other files keep their form
    Json box = Json::object();
    for (int t = 0; t < model::kModelTerms; ++t) {
      box[model::ToString(static_cast<model::ModelTerm>(t))] = d.model_box.half_width[t];
    }
    j["design"]["model_box"] = std::move(box);
  }
  j["model"] = {{"name", s.model.name()},
                {"source", s.model.source()},
                {"A0", ToJson(s.model.A0())},
                {"A1", ToJson(s.model.A1())},
                {"A2", ToJson(s.model.A2())},
                {"B", ToJson(s.model.B())},
                {"E", ToJson(s.model.E())}};
  j["interpolation"] = ToString(s.interpolation);
  j["certified_range"] = Json::array({s.certified_range[0], s.certified_range[1]});
  j["speeds"] = s.speeds;
  Json k = Json::array(), y = Json::array(), kbar = Json::array();
  for (const auto& r : s.K) k.push_back(ToJson(r));
  for (const auto& m : s.Y) y.push_back(ToJson(m));
  for (const auto& r : s.Kbar) kbar.push_back(ToJson(r));
  j["K"] = std::move(k);
  j["Y"] = std::move(y);
  j["Kbar"] = std::move(kbar);
  if (!s.held.empty()) j["held_gains"] = s.held;
  return j;
}

// Checks the parts of a schedule that the parser checks after reading the numbers.
void Validate(const GainSchedule& s, const std::string& source) {
  const std::size_t n = s.speeds.size();
  if (n < 2) Fail(source, "speeds", "found " + std::to_string(n) + " speeds", "at least 2");
  for (std::size_t i = 1; i < n; ++i) {
    if (!(s.speeds[i] > s.speeds[i - 1])) {
      std::ostringstream found;
      found << "speeds[" << i << "] = " << s.speeds[i] << " after " << s.speeds[i - 1];
      Fail(source, "speeds[" + std::to_string(i) + "]", found.str(),
           "strictly increasing speeds");
    }
  }
  auto length = [&](const char* key, std::size_t size) {
    if (size != n) {
      Fail(source, key, "found " + std::to_string(size) + " entries",
           std::to_string(n) + " (one per speed)");
    }
  };
  length("K", s.K.size());
  length("Y", s.Y.size());
  length("Kbar", s.Kbar.size());
  if (!s.held.empty()) {
    length("held_gains", s.held.size());
    const std::size_t h = s.held.front().size();
    for (std::size_t i = 0; i < n; ++i) {
      if (s.held[i].size() != h || h == 0 || h > kMaxHeldInputs) {
        Fail(source, "held_gains[" + std::to_string(i) + "]",
             "found " + std::to_string(s.held[i].size()) + " entries",
             "1.." + std::to_string(kMaxHeldInputs) + " gains, as many at every speed");
      }
    }
    if (s.interpolation != Interpolation::kLinearK) {
      Fail(source, "interpolation", "found \"paper\" with held_gains",
           "\"linear-K\" (a design for a delay is linear in v between its grid points)");
    }
    // The delay is what the check certifies the held gains for, and their number follows
    // from it at the controller's 10 ms; a held design's check costs a spectral radius per
    // fine speed and delay, so its grid is kept to what a design needs.
    const double d = s.design.delay_ms;
    const std::size_t want =
        d > 0 && d < 1e4 ? static_cast<std::size_t>(std::floor(d / 10.0 + 1e-9)) + 1 : 0;
    if (!(d > 0 && want <= kMaxHeldInputs)) {
      Fail(source, "design.delay_ms", "found " + std::to_string(d) + " with held_gains",
           "0 < delay_ms < " + std::to_string(10 * kMaxHeldInputs));
    }
    if (h != want) {
      Fail(source, "held_gains[0]", "found " + std::to_string(h) + " gains",
           std::to_string(want) + " for design.delay_ms " + std::to_string(d) + " at 10 ms");
    }
    if (n > kMaxHeldScheduleSpeeds) {
      Fail(source, "speeds", "found " + std::to_string(n) + " speeds with held_gains",
           "at most " + std::to_string(kMaxHeldScheduleSpeeds) + " for a design for a delay");
    }
  } else if (s.design.delay_ms != 0) {
    Fail(source, "design.delay_ms", "found a delay without held_gains", "no delay_ms in a plain design");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string key = "Y[" + std::to_string(i) + "]";
    const Matrix4& y = s.Y[i];
    const double scale = std::max(1.0, y.cwiseAbs().maxCoeff());
    if ((y - y.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      Fail(source, key, "not symmetric", "a symmetric positive definite 4x4 matrix");
    }
    Eigen::SelfAdjointEigenSolver<Matrix4> es(y, Eigen::EigenvaluesOnly);
    if (!(es.eigenvalues()(0) > 1e-12 * scale)) {
      std::ostringstream found;
      found << "smallest eigenvalue " << es.eigenvalues()(0);
      Fail(source, key, found.str(), "a symmetric positive definite 4x4 matrix");
    }
    if (s.interpolation == Interpolation::kPaper) {
      // K = K̄·Y⁻¹ at the grid points, or the file contradicts itself.
      const RowVector4 k = y.llt().solve(s.Kbar[i].transpose()).transpose();
      const double err = (k - s.K[i]).cwiseAbs().maxCoeff();
      if (!(err <= 1e-6 * std::max(1.0, k.cwiseAbs().maxCoeff()))) {
        std::ostringstream found;
        found << "K[" << i << "] differs from Kbar[" << i << "]·Y[" << i << "]⁻¹ by " << err;
        Fail(source, "K[" + std::to_string(i) + "]", found.str(),
             "K = Kbar·Y⁻¹ at every grid point (interpolation \"paper\")");
      }
    }
  }
  const double lo = s.certified_range[0], hi = s.certified_range[1];
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || lo < s.speeds.front() - 1e-12 ||
      hi > s.speeds.back() + 1e-12) {
    std::ostringstream found, expected;
    found << "[" << lo << ", " << hi << "]";
    expected << "lo <= hi within the grid [" << s.speeds.front() << ", " << s.speeds.back()
             << "]";
    Fail(source, "certified_range", found.str(), expected.str());
  }
}

// Turns the text into a DOM only once it is known to be within the limits, so that hostile
// input fails with a message naming where, not with a crash or an unbounded allocation.
Json ParseDocument(std::string_view text, const std::string& source) {
  // Shape first, without a DOM: what passes cannot make nlohmann recurse or allocate without
  // bound (issue 10: a deeply nested document crashed the controller in an error message).
  input::CheckJsonLimits(text, kLimits, source, Expected());
  Json root;
  {
    PathTrackingSax sax(root);
    const bool ok = Json::sax_parse(text, &sax);
    if (!ok) {
      std::ostringstream found;
      found << "not valid JSON at byte " << sax.position()
            << (sax.position() >= text.size() ? " (the text ends early: truncated?)" : "")
            << " (" << sax.what() << ")";
      Fail(source, sax.path(), found.str(),
           "a complete JSON document with finite numbers (format " +
               std::string(kGainScheduleFormat) + ")");
    }
  }
  return root;
}

// The design block is the schedule's provenance (how it was made); every field is required
// and range-checked, so a hand-edited file cannot claim a design that was never possible.
DesignParameters ReadDesign(const Reader& r, const Json& d) {
  const std::string& source = r.source;
  DesignParameters p;
  p.v_min = r.Number(r.Member(d, "design", "v_min"), "design.v_min");
  p.v_max = r.Number(r.Member(d, "design", "v_max"), "design.v_max");
  if (!(p.v_max > p.v_min)) Fail(source, "design.v_max", "not above design.v_min", "v_max > v_min");
  p.grid_intervals = r.Integer(r.Member(d, "design", "grid_intervals"), "design.grid_intervals");
  if (p.grid_intervals < 1) Fail(source, "design.grid_intervals", "found < 1", "an integer >= 1");
  p.rho = r.Number(r.Member(d, "design", "rho"), "design.rho");
  if (p.rho < 0) Fail(source, "design.rho", "found a negative number", "a number >= 0");
  p.zeta = r.Number(r.Member(d, "design", "zeta"), "design.zeta");
  if (!(p.zeta >= 0 && p.zeta < 1)) Fail(source, "design.zeta", "found " + std::to_string(p.zeta), "0 <= zeta < 1");
  p.omega_n = r.PositiveNumber(r.Member(d, "design", "omega_n"), "design.omega_n");
  p.disk_radius = r.PositiveNumber(r.Member(d, "design", "disk_radius"), "design.disk_radius");
  p.actuator_limit =
      r.PositiveNumber(r.Member(d, "design", "actuator_limit"), "design.actuator_limit");
  p.margin = r.Number(r.Member(d, "design", "margin"), "design.margin");
  p.y_max = r.Number(r.Member(d, "design", "y_max"), "design.y_max");
  if (p.y_max < 0) Fail(source, "design.y_max", "found a negative number", "0 (no bound) or > 1");
  {
    const Json& t = r.Member(d, "design", "two_sided_rate");
    if (!t.is_boolean()) Fail(source, "design.two_sided_rate", "found " + Describe(t), "true or false");
    p.two_sided_rate = t.get<bool>();
  }
  if (d.contains("segment_conditions")) {  // written since issue 30; absent: grid points only
    const Json& t = d["segment_conditions"];
    if (!t.is_boolean()) Fail(source, "design.segment_conditions", "found " + Describe(t), "true or false");
    p.segment_conditions = t.get<bool>();
  }
  p.decay_rate = r.Number(r.Member(d, "design", "decay_rate"), "design.decay_rate");
  if (p.decay_rate < 0) Fail(source, "design.decay_rate", "found a negative number", "a number >= 0");
  // Issue 29; optional, so that the files written before it still read (as 0: none).
  if (d.contains("speed_error")) {
    p.speed_error = r.Number(d["speed_error"], "design.speed_error");
    if (!(p.speed_error >= 0 && p.speed_error < 0.5)) {
      Fail(source, "design.speed_error", "found " + std::to_string(p.speed_error), "0 <= speed_error < 0.5");
    }
  }
  if (d.contains("delay_ms")) {  // issue 26; absent: a plain design
    p.delay_ms = r.Number(d["delay_ms"], "design.delay_ms");
    if (!(p.delay_ms >= 0 && p.delay_ms <= 1000)) {
      Fail(source, "design.delay_ms", "found " + std::to_string(p.delay_ms), "0 <= delay_ms <= 1000");
    }
  }
  if (d.contains("model_box")) p.model_box = ReadModelBox(r, d["model_box"], source);
  p.trace_weight = r.Number(r.Member(d, "design", "trace_weight"), "design.trace_weight");
  p.state_scale =
      r.PositiveNumber(r.Member(d, "design", "state_scale"), "design.state_scale");
  p.objective = r.String(r.Member(d, "design", "objective"), "design.objective");
  p.solver = r.String(r.Member(d, "design", "solver"), "design.solver");
  p.status = r.String(r.Member(d, "design", "status"), "design.status");
  p.iterations = r.Integer(r.Member(d, "design", "iterations"), "design.iterations");
  p.solve_time_s = r.Number(r.Member(d, "design", "solve_time_s"), "design.solve_time_s");
  p.refinements = r.Integer(r.Member(d, "design", "refinements"), "design.refinements");
  return p;
}

// The model the schedule was designed for, kept so that a loader can refuse the schedule for
// a different bicycle (RequireSameModel).
model::LpvModel ReadModel(const Reader& r, const Json& m) {
  const std::string model_name = r.String(r.Member(m, "model", "name"), "model.name");
  const std::string model_source =
      m.contains("source") ? r.String(m["source"], "model.source") : std::string();
  return model::LpvModel(model_name, r.Mat4(r.Member(m, "model", "A0"), "model.A0"),
                         r.Mat4(r.Member(m, "model", "A1"), "model.A1"),
                         r.Mat4(r.Member(m, "model", "A2"), "model.A2"),
                         r.Row4(r.Member(m, "model", "B"), "model.B").transpose(),
                         r.Row4(r.Member(m, "model", "E"), "model.E").transpose(),
                         model_source);
}

// The gains themselves: the speed grid, one K, Y and Kbar per speed (the array lengths are
// checked before any element is read) and the range the check certified.
void ReadGrid(const Reader& r, const Json& root, GainSchedule* s) {
  const Json& speeds = r.Array(r.Member(root, "", "speeds"), "speeds", 0, "speeds in m/s");
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    s->speeds.push_back(r.Number(speeds[i], "speeds[" + std::to_string(i) + "]"));
  }
  const std::size_t n = s->speeds.size();
  const Json& k = r.Member(root, "", "K");
  const Json& y = r.Member(root, "", "Y");
  const Json& kbar = r.Member(root, "", "Kbar");
  r.Array(k, "K", n, "gain rows [k_phi, k_delta, k_phi_dot, k_delta_dot] (one per speed)");
  r.Array(y, "Y", n, "4x4 matrices (one per speed)");
  r.Array(kbar, "Kbar", n, "rows of 4 numbers (one per speed)");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    s->K.push_back(r.Row4(k[i], "K" + idx));
    s->Y.push_back(r.Mat4(y[i], "Y" + idx));
    s->Kbar.push_back(r.Row4(kbar[i], "Kbar" + idx));
  }
  const Json& range = r.Array(r.Member(root, "", "certified_range"), "certified_range", 2,
                              "speeds [lo, hi] in m/s");
  s->certified_range = {r.Number(range[0], "certified_range[0]"),
                        r.Number(range[1], "certified_range[1]")};
  if (!root.contains("held_gains")) return;  // issue 26; absent: the paper's u = K·x
  const Json& held = r.Array(root["held_gains"], "held_gains", n, "rows of held gains (one per speed)");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string path = "held_gains[" + std::to_string(i) + "]";
    const Json& row = r.Array(held[i], path, 0, "numbers");
    if (row.empty() || row.size() > kMaxHeldInputs) {
      Fail(r.source, path, "found " + std::to_string(row.size()) + " entries",
           "1.." + std::to_string(kMaxHeldInputs) + " gains");
    }
    std::vector<double> gains;
    for (std::size_t k = 0; k < row.size(); ++k) {
      gains.push_back(r.Number(row[k], path + "[" + std::to_string(k) + "]"));
    }
    s->held.push_back(std::move(gains));
  }
}

}  // namespace

const char* ToString(Interpolation interpolation) {
  return interpolation == Interpolation::kPaper ? "paper" : "linear-K";
}

GainSchedule ParseGainSchedule(std::string_view text, const std::string& source) {
  Json root = ParseDocument(text, source);
  const Reader r{source};
  if (!root.is_object()) Fail(source, "(document)", "found " + Describe(root), "a JSON object");
  const std::string format = r.String(r.Member(root, "", "format"), "format");
  if (format != kGainScheduleFormat) {
    Fail(source, "format", "found \"" + format + "\"", "\"" + std::string(kGainScheduleFormat) + "\"");
  }

  GainSchedule s;
  s.schedule_id = r.String(r.Member(root, "", "schedule_id"), "schedule_id");
  if (s.schedule_id.empty()) Fail(source, "schedule_id", "found an empty string", "a non-empty id");
  if (root.contains("label")) s.label = r.String(root["label"], "label");

  s.design = ReadDesign(r, r.Member(root, "", "design"));
  s.model = ReadModel(r, r.Member(root, "", "model"));

  const std::string interp = r.String(r.Member(root, "", "interpolation"), "interpolation");
  if (interp == "paper") {
    s.interpolation = Interpolation::kPaper;
  } else if (interp == "linear-K") {
    s.interpolation = Interpolation::kLinearK;
  } else {
    Fail(source, "interpolation", "found \"" + interp + "\"", "\"paper\" or \"linear-K\"");
  }

  ReadGrid(r, root, &s);
  Validate(s, source);
  return s;
}

GainSchedule ParseGainScheduleFile(const std::string& path) {
  return ParseGainSchedule(ReadGainScheduleFile(path), path);
}

std::string ReadGainScheduleFile(const std::string& path) {
  try {
    return input::ReadBoundedFile(path, kMaxGainScheduleBytes, "gain schedule file");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());  // unreadable: a user error like any other
  }
}

std::string SerializeGainSchedule(const GainSchedule& schedule) {
  Validate(schedule, "schedule '" + schedule.schedule_id + "'");
  if (schedule.schedule_id.empty()) {
    throw std::invalid_argument("SerializeGainSchedule: the schedule has no schedule_id");
  }
  return ToJsonUnchecked(schedule).dump(1) + "\n";
}

void WriteGainScheduleFile(const GainSchedule& schedule, const std::string& path) {
  WriteFileAtomically(path, SerializeGainSchedule(schedule));
}


}  // namespace riderless::gains
