#pragma once

/// @file
/// Every number the paper prints, beside the project's value and why they differ: the
/// table of `riderless report` (and docs/paper.md). The project's
/// values come from this build's own runs and analyses, never from a copy.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/plant/recorder.h"
#include "sensor_account.h"
#include "slap_account.h"

namespace riderless::tools {

/// One row of the table.
struct Claim {
  std::string figure;  ///< where the paper says it: "Fig. 3", "eq. (9)", "text"
  std::string what;    ///< "eigenvalues at v = 0"
  std::string paper;   ///< as the paper prints it
  std::string ours;    ///< this build's value
  std::string why;     ///< the difference explained (or "agrees")
  bool agrees = false; ///< within the paper's printed precision

  nlohmann::json ToJson() const;
};

/// What the report measured: the paper's three experiments (records and `riderless run`
/// summaries) under the least-gain schedule, the controlled and slapped ones again under the
/// paper-sized schedule, the open-loop eigen-analysis of the paper's model, the check (with
/// the proof) of both schedules, and the slap accounted for (AccountForTheSlap).
struct PaperEvidence {
  plant::Record uncontrolled, controlled, slap;
  nlohmann::json uncontrolled_summary, controlled_summary, slap_summary;
  nlohmann::json eigenvalues;  ///< plant::EigenvalueReport of the paper's model, v in [0, 10]
  gains::GainSchedule schedule;  ///< the least-gain one
  gains::CheckReport check;
  plant::Record controlled_paper_gain, slap_paper_gain;
  nlohmann::json controlled_paper_gain_summary, slap_paper_gain_summary;
  gains::GainSchedule paper_gain_schedule;  ///< the paper-sized one
  gains::CheckReport paper_gain_check;
  /// The slap with the scenario's pulse, measured on the runs through the services, and with
  /// the pulse fitted to the paper's peak (in-process), per schedule; the slowest pole of
  /// each loop at 1.6–2.1 m/s.
  SlapResponse slap_shipped, slap_shipped_paper_gain, slap_fit, slap_fit_paper_gain;
  double slowest_pole = 0.0, slowest_pole_paper_gain = 0.0;
  /// The controlled run extended on the simulated sensor chain through the services
  /// (riderless-plant --sensors --record-estimate, the least-gain schedule), what its record
  /// measured, and the prototype's chain on the same sensors in-process (sensor_account.h).
  plant::Record controlled_sensors;
  nlohmann::json controlled_sensors_summary;
  SensorRunStats sensors;
  PrototypeChainRun prototype_chain;
};

/// Fills the slap's account in `e` from its records and schedules (slap_account.h).
void AccountForTheSlap(PaperEvidence& e);

/// The account as a table: observable, the paper's value, then for each schedule the run with
/// the scenario's pulse and the run with the fitted one.
std::vector<std::string> SlapHeader(const PaperEvidence& e);
std::vector<std::vector<std::string>> SlapRows(const PaperEvidence& e);
nlohmann::json SlapAccountJson(const PaperEvidence& e);

/// The table, in the paper's order.
std::vector<Claim> PaperClaims(const PaperEvidence& evidence);

/// The speed at which the two unstable real eigenvalues of A(v) meet and become the weave
/// pair (the paper: "≈ 0.5 m/s"), from an eigenvalue report; NaN if they never do.
double WeavePairForms(const nlohmann::json& eigenvalue_report);

}  // namespace riderless::tools
