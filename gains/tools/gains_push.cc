#include "gains_push.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/input/bounded_text.h"

namespace riderless::gains_tool {
namespace {

struct PushArgs {
  std::string file;
  bus::BusOptions bus;
  std::uint32_t bicycle_id = 1;
  double timeout_s = 10;
  bool force = false;
  bool json = false;
  int controllers = 1;  ///< acknowledgements (from distinct controllers) to wait for
};

int Push(const PushArgs& a) {
  bus::GainSchedule msg;
  msg.bicycle_id = a.bicycle_id;
  try {
    // --force sends what a controller will refuse, up to what the bus carries (idl/riderless.idl).
    msg.document = a.force ? input::ReadBoundedFile(a.file, bus::kMaxGainDocumentBytes,
                                                    "gain schedule file")
                           : gains::ReadGainScheduleFile(a.file);
  } catch (const std::exception& e) {
    std::cerr << "riderless-gains push: not sent: " << e.what() << "\n";
    return 2;
  }
  // The one parser, here too: a file that cannot be a schedule is refused before it is sent
  // (--force sends it anyway, to see what a controller does with it).
  try {
    msg.schedule_id = gains::ParseGainSchedule(msg.document, a.file).schedule_id;
  } catch (const std::exception& e) {
    if (!a.force) {
      std::cerr << "riderless-gains push: not sent: " << e.what() << "\n";
      return 2;
    }
  }
  std::random_device rd;
  msg.request_id = (static_cast<std::uint64_t>(rd()) << 32 | rd()) | 1u;

  auto participant = bus::CreateParticipant(a.bus);
  auto writer = participant->CreateWriter<bus::GainSchedule>({.bicycle_id = a.bicycle_id});
  auto acks = participant->CreateReader<bus::GainScheduleAck>({.bicycle_id = a.bicycle_id});
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(a.timeout_s));
  // Transient-local: a controller that matches a moment later still gets it; but the ack
  // reader must be matched before the answer comes, so wait for both sides first.
  while (Clock::now() < end &&
         (writer->Status().matched_readers == 0 || acks->Status().matched_writers == 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!writer->Write(msg)) {
    std::cerr << "riderless-gains push: the middleware refused the sample\n";
    return 3;
  }
  // Each controller of the bicycle (a primary and its standbys) answers for itself: its
  // source_id and the schedule it holds afterwards.
  bus::GainScheduleAck ack;
  std::vector<std::uint32_t> answered;
  bool all_accepted = true;
  while (Clock::now() < end && static_cast<int>(answered.size()) < a.controllers) {
    if (!acks->Wait(std::chrono::milliseconds(50))) continue;
    while (acks->Take(ack)) {
      if (ack.request_id != msg.request_id || ack.bicycle_id != a.bicycle_id) continue;
      if (std::find(answered.begin(), answered.end(), ack.source_id) != answered.end()) continue;
      answered.push_back(ack.source_id);
      all_accepted = all_accepted && ack.accepted;
      if (a.json) {
        std::cout << nlohmann::json{{"request_id", ack.request_id},
                                    {"schedule_id", ack.schedule_id.str()},
                                    {"accepted", ack.accepted},
                                    {"active_schedule_id", ack.active_schedule_id.str()},
                                    {"reason", ack.reason.str()},
                                    {"controller", ack.source_id}}
                         .dump()
                  << std::endl;
      } else if (ack.accepted) {
        std::cout << "accepted: schedule " << ack.schedule_id.view() << " is active on bicycle "
                  << a.bicycle_id;
        if (a.controllers > 1) std::cout << " (controller " << ack.source_id << ")";
        std::cout << "\n";
      } else {
        std::cout << "rejected";
        if (a.controllers > 1) std::cout << " by controller " << ack.source_id;
        std::cout << ": " << ack.reason.view() << "\n"
                  << "still active: " << ack.active_schedule_id.view() << "\n";
      }
      if (static_cast<int>(answered.size()) == a.controllers) break;
    }
  }
  if (static_cast<int>(answered.size()) == a.controllers) return all_accepted ? 0 : 1;
  std::cerr << "riderless-gains push: " << answered.size() << " of " << a.controllers
            << " acknowledgement(s) from the controllers of bicycle " << a.bicycle_id
            << " on domain " << a.bus.domain_id << " within " << a.timeout_s << " s\n";
  return 3;
}

}  // namespace

void AddPushCommand(CLI::App& app, Action* action) {
  auto* cmd = app.add_subcommand(
      "push", "send a schedule to the controllers of a bicycle over the bus and wait for the ack");
  auto args = std::make_shared<PushArgs>();
  cmd->footer("Exit status: 0 accepted; 1 rejected (the running schedule stays active); 2 usage, or "
              "the file fails the local parse (not sent; --force sends it anyway); 3 no acknowledgement.");
  cmd->add_option("FILE", args->file, "gain schedule file")->required();
  bus::AddBusOptions(*cmd, args->bus, "operator");
  cmd->add_option("--bicycle-id", args->bicycle_id, "which bicycle's controllers")
      ->capture_default_str();
  cmd->add_option("--timeout", args->timeout_s, "seconds to wait for the acknowledgement")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "send even if the file fails the local parse");
  cmd->add_flag("--json", args->json,
                "print each acknowledgement as one JSON object (a line per controller)");
  cmd->add_option("--controllers", args->controllers,
                  "wait for this many controllers' acknowledgements (a primary and its "
                  "standbys: each says which schedule it holds)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([args, action] { *action = [args] { return Push(*args); }; });
}

}  // namespace riderless::gains_tool
