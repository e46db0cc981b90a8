#pragma once

/// @file
/// The gain schedule file ("riderless.gain-schedule/1", documented in gains/README.md) and
/// its one parser and writer. Every tool and the controller read schedules through
/// ParseGainScheduleFile; nothing else parses the format. Not for the real-time path (it
/// allocates); the real-time side is GainScheduleEvaluator.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "riderless/model/lpv_model.h"
#include "riderless/model/model_box.h"

namespace riderless::gains {

using Vector4 = Eigen::Matrix<double, 4, 1>;
using RowVector4 = Eigen::Matrix<double, 1, 4>;
using Matrix4 = Eigen::Matrix<double, 4, 4>;

/// The value of the file's "format" key.
inline constexpr std::string_view kGainScheduleFormat = "riderless.gain-schedule/1";

/// Limits of a schedule document (gains/README.md, "Limits"): its size in bytes, and the
/// number of grid speeds (also the longest array). Over either it is refused unparsed.
inline constexpr std::size_t kMaxGainScheduleBytes = 1 << 20;
inline constexpr std::size_t kMaxGainScheduleSpeeds = 1024;

/// The most commands in flight a schedule's held gains may feed back ("held_gains"): the
/// controller remembers its last 32 torques, so a design for up to 310 ms at 10 ms.
inline constexpr std::size_t kMaxHeldInputs = 32;
/// The most grid speeds a schedule with held gains may have (its check looks at every delay
/// up to design.delay_ms at ten fine speeds per interval: bounded to seconds).
inline constexpr std::size_t kMaxHeldScheduleSpeeds = 128;

/// How K(v) is formed between grid points.
enum class Interpolation {
  kPaper,    ///< "paper": Y(v) and K̄(v) linear in v, K(v) = K̄(v)·Y(v)⁻¹ (the paper's way)
  kLinearK,  ///< "linear-K": K(v) linear in v between the grid gains
};

/// "paper" or "linear-K".
const char* ToString(Interpolation interpolation);

/// The settings the schedule was designed with ("design" in the file).
struct DesignParameters {
  double v_min = 0.0;            ///< m/s
  double v_max = 5.0;            ///< m/s (the paper's γ)
  int grid_intervals = 100;      ///< N of the uniform starting grid (the final grid may be refined)
  double rho = 0.5;              ///< bound on |v̇|, m/s²
  double zeta = 0.6;             ///< minimum damping ratio of the closed-loop poles
  double omega_n = 20.0;         ///< the paper's ω_n, rad/s
  double disk_radius = 25.0;     ///< radius of the pole disk actually imposed, rad/s
  double actuator_limit = 1.5;   ///< steering-torque limit, N·m
  double decay_rate = 0.3;       ///< α of the rate family (… + 2αY ⪯ …), 1/s
  double speed_error = 0.0;      ///< ε the rate family was made robust to (0: none; optional key)
  /// The model errors the rate family was made robust to (empty: none; key absent then)
  model::ModelBox model_box;
  bool two_sided_rate = true;    ///< (8) imposed with backward differences too
  /// (8)–(10) imposed on every Bernstein coefficient of each segment, not only at the grid
  /// points, so that they hold at every speed between them (key absent in older files: false)
  bool segment_conditions = false;
  double margin = 1e-3;          ///< ε of the strict inequalities (… ⪯ −ε·I), with Ỹ ⪰ I
  double y_max = 0.0;            ///< Ỹ ⪯ y_max·I (so cond(Ỹ) ≤ y_max); 0: no such bound
  double trace_weight = 1.0;     ///< μ of the objective's trace term
  double state_scale = 10.0;     ///< s of the scaled state [φ, δ, φ̇/s, δ̇/s] the LMIs used, 1/s
  std::string objective;         ///< what was minimised, in words
  std::string solver;            ///< "csdp", "sdpa" or "dsdp"
  std::string status;            ///< the solver's final status
  int iterations = 0;            ///< of the last solve
  double solve_time_s = 0.0;     ///< all solves of the run, s
  int refinements = 0;           ///< grid refinement rounds that were needed
  /// Issue 26: the round-trip command delay D the held gains were designed for (held_input_design.h),
  /// ms; 0 < D < 320 with held gains, whose number is then ⌊D / 10 ms⌋ + 1. 0: a plain design
  /// (key absent).
  double delay_ms = 0.0;
};

/// A gain schedule as stored in the file. The vectors all have one entry per speed.
struct GainSchedule {
  std::string schedule_id;
  std::string label;
  DesignParameters design;
  /// The bicycle the schedule was designed for (name and coefficients).
  model::LpvModel model{"unset", Matrix4::Zero(), Matrix4::Zero(), Matrix4::Zero(),
                        Vector4::Zero(), Vector4::Zero()};
  std::vector<double> speeds;      ///< m/s, strictly increasing, at least 2
  std::vector<RowVector4> K;       ///< u = K·x, [N·m/rad, N·m/rad, N·m·s/rad, N·m·s/rad]
  std::vector<Matrix4> Y;          ///< symmetric positive definite
  std::vector<RowVector4> Kbar;    ///< K̄ = K·Y
  /// A design for a command delay (issue 26, held_input_design.h): the command is
  /// u_k = K·x_k + Σ_i held[j][i−1]·u_{k−i}, the controller's own last commands fed back; one
  /// row per speed, all of one length, 1..kMaxHeldInputs. Empty: the paper's u = K·x (the key
  /// "held_gains" absent). Linear in v between the grid points, as K is with "linear-K",
  /// the only interpolation such a schedule has.
  std::vector<std::vector<double>> held;
  Interpolation interpolation = Interpolation::kPaper;
  std::array<double, 2> certified_range{0.0, 0.0};  ///< [lo, hi] ⊆ [speeds.front(), speeds.back()]
};

/// Parses a schedule from `text`; `source` (a file name) is used in messages only.
/// Throws std::invalid_argument "<source>: <path>: <what> exceeds the limit of <n> (<limit>);
/// expected …" before any parse when the text breaks a limit (document size, nesting depth,
/// array length — that is, number of speeds —, object members, string length), and
/// otherwise with a message "<source>: key '<key>': <what was found>;
/// expected <what>" when the text is not JSON (also when truncated), the format tag is
/// wrong, a number is not finite (strings such as "NaN", or overflowing literals like
/// 1e999) or beyond 1e12, an array has the wrong length, the speeds do not increase strictly, a Y is not
/// symmetric positive definite, K does not equal K̄·Y⁻¹ at a grid point (paper
/// interpolation), the interpolation is unknown, or the certified range lies outside the grid.
GainSchedule ParseGainSchedule(std::string_view text, const std::string& source);

/// Reads and parses `path` (as ParseGainSchedule; unreadable files throw too).
GainSchedule ParseGainScheduleFile(const std::string& path);

/// The text of `path`, refused (std::invalid_argument naming the limit) unless it is a
/// regular file of at most kMaxGainScheduleBytes: for readers that send the text on unparsed.
std::string ReadGainScheduleFile(const std::string& path);

/// The schedule as the file's JSON text (ends with a newline). Validates first, as the
/// parser would, and throws std::invalid_argument if the schedule would not parse back.
std::string SerializeGainSchedule(const GainSchedule& schedule);

/// Writes the schedule to `path` atomically: a temporary file in the same folder is
/// written, fsync'ed and renamed over `path` (then the folder is fsync'ed). On any failure
/// the temporary is removed, `path` is left as it was, and std::runtime_error (or
/// std::invalid_argument for an invalid schedule) is thrown.
void WriteGainScheduleFile(const GainSchedule& schedule, const std::string& path);

/// Writes `contents` to `path` atomically, as WriteGainScheduleFile does.
void WriteFileAtomically(const std::string& path, std::string_view contents);

/// Throws std::invalid_argument "<source>: key 'model': …; expected …" unless the schedule
/// was designed for `bicycle` (model::LpvModel::SameAs with `tol`): the message names the
/// first coefficient that differs. For a controller refusing a schedule made for another bicycle.
void RequireSameModel(const GainSchedule& schedule, const model::LpvModel& bicycle,
                      const std::string& source, double tol = 1e-9);

/// A content id: "<label>-<16 hex digits>", the digits an FNV-1a hash of the model, the
/// grid, K, Y, K̄, interpolation and certified range (label "schedule" if empty). Two
/// schedules with the same gains for the same bicycle get the same id.
std::string ComputeScheduleId(const GainSchedule& schedule);

}  // namespace riderless::gains
