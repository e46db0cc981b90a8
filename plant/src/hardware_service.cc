#include "hardware_service.h"

#include <memory>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "bus_command_source.h"
#include "plant_metrics.h"
#include "riderless/bus/bus.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/run_summary.h"
#include "riderless/process/realtime.h"
#include "riderless/process/shutdown.h"

namespace riderless::plant {
namespace {

// A real motor gets only a torque that answers the state it was computed from: a command
// for an earlier state is dropped (counted), so the board holds its last one and, if that
// goes on, its watchdog zeroes the motor. The State still counts it late for the monitor.
class FreshOnly final : public CommandSource {
 public:
  explicit FreshOnly(CommandSource& inner) : inner_(inner) {}
  CommandSample Command(const PlantState& s) override {
    CommandSample c = inner_.Command(s);
    if (c.status == CommandSample::Status::kLate) {
      ++dropped_;
      c.status = CommandSample::Status::kMissing;
    }
    return c;
  }
  std::uint64_t dropped() const { return dropped_; }

 private:
  CommandSource& inner_;
  std::uint64_t dropped_ = 0;
};

constexpr int kReadyFrames = 3;

void StandStill(HardwareGateway& gw, const HardwareRunOptions& h) {
  const auto need = static_cast<std::uint64_t>(h.standstill_s / gw.period() + 0.5);
  spdlog::info("board on {}: estimating the gyro bias over {:.1f} s standing still", gw.name(),
               h.standstill_s);
  const std::int64_t give_up = bus::MonotonicNowNs() + static_cast<std::int64_t>(h.standstill_wait_s * 1e9);
  while (!(gw.estimator().standstill() && gw.estimator().standstill_frames() >= need)) {
    if (process::ShutdownRequested()) throw std::runtime_error("stopped before the run");
    if (bus::MonotonicNowNs() > give_up) {
      throw std::runtime_error(
          "the bicycle did not stand still for " + std::to_string(h.standstill_s) + " s within " +
          std::to_string(h.standstill_wait_s) +
          " s (wheel pulses, or no frames): hold it still before the run, or lower --standstill-s");
    }
    gw.SendHeartbeat(false);
    gw.advance();
  }
  spdlog::info("gyro bias {:.4f} deg/s, pendulum roll {:.2f} deg", gw.estimator().gyro_bias() * 180 / M_PI,
               gw.estimator().pendulum_roll() * 180 / M_PI);
}

}  // namespace

nlohmann::json RunOnHardware(HardwareGateway& gw, const BusRunOptions& o, const HardwareRunOptions& h) {
  auto participant = bus::CreateParticipant(o.bus);
  const int raised = process::RaiseMiddlewareThreads(o.rt);
  if (!gw.Connect(static_cast<std::int64_t>(h.connect_timeout_s * 1e9))) {
    throw std::runtime_error("no board: " + gw.error());
  }
  StandStill(gw, h);

  CommandDeadline deadline;
  deadline.period_ns = static_cast<std::int64_t>(gw.period() * 1e9 + 0.5);
  deadline.uncontrolled = !o.controlled;
  BusCommandSource source(*participant, gw, o.bicycle_id, o.model_name, gw.torque_limit(), deadline,
                          process::ProcessSourceId());
  if (o.controlled) {
    spdlog::info("waiting up to {:.0f} s for a controller on domain {} ({})", o.wait_for_controller_s,
                 o.bus.domain_id, bus::ToString(o.bus.middleware));
    gw.SendHeartbeat(false);
    if (!source.Handshake(gw.read(), static_cast<std::int64_t>(o.wait_for_controller_s * 1e9))) {
      throw std::runtime_error("no controller answered within " + std::to_string(o.wait_for_controller_s) +
                               " s: is riderless-controller running on domain " +
                               std::to_string(o.bus.domain_id) + " with a matching --bicycle-id?");
    }
  }
  // What the line buffered while we talked to the controller is history now.
  gw.Drain();
  // READY is one 10-byte frame, and on a noisy line one of them may be refused (at 1 % of
  // bytes corrupted, one in ten): a board that never hears READY holds the bicycle for good.
  // Say it three times over (30 bytes, 0.7 ms at 460 800 baud): the board acts on the first
  // it takes, and each is a heartbeat (zero torque, the watchdog re-armed) until the run's
  // first command.
  for (int i = 0; i < kReadyFrames; ++i) gw.SendHeartbeat(true);
  gw.StartRun();
  gw.advance();  // the run's first frame
  spdlog::info("READY: the board may release the bicycle");

  std::unique_ptr<Recorder> recorder;
  if (!o.record_path.empty()) {
    recorder = std::make_unique<Recorder>(
        o.record_path,
        RecordLayout{o.record_legs ? RecordColumns::kWithLegs : RecordColumns::kStandard, o.record_estimate});
  }
  std::unique_ptr<PlantMetrics> metrics;
  if (!o.http.empty()) {
    metrics = std::make_unique<PlantMetrics>(live::ParseListenAddress(o.http), o.bicycle_id,
                                             gw.period());
    spdlog::info("/metrics on http://{}", o.http);
  }
  RunSummary summary(gw.period());
  FreshOnly fresh(source);
  PlantLoop loop(gw, fresh, summary, recorder.get(), o.duration_s);
  const nlohmann::json rt = process::EnterRealtime(o.rt);
  bool link_was_lost = false;
  const std::int64_t run_start = bus::MonotonicNowNs();
  for (;;) {
    if (process::ShutdownRequested()) break;
    source.SetPeriodStart(gw.period_start_ns());
    const PlantLoop::TickResult r = loop.Tick();
    if (!r.ran) break;
    if (r.command.status != CommandSample::Status::kMissing &&
        gw.last_period().status == CommandStatus::kRejected) {
      source.CountRejected();
    }
    if (metrics) {
      // The board's frames pace the loop: no timer to be late against (-1).
      metrics->OnPeriod(r.command, gw.last_period(), -1);
      metrics->OnOwnership(source.arbiter());
      metrics->OnLink(gw.read());
    }
    if (gw.link_lost() != link_was_lost) {
      link_was_lost = gw.link_lost();
      // Said outside the loop's period budget only once per change (the loop is paced by
      // the board, which is gone when this says so).
      if (link_was_lost) spdlog::error("link to the board lost ({}); reconnecting", gw.error());
    }
    if (gw.board_run_over()) break;
  }
  const double wall_s = static_cast<double>(bus::MonotonicNowNs() - run_start) / 1e9;
  source.PublishFinal(gw.read(), gw.period_start_ns() + deadline.period_ns);
  loop.Finish();
  if (recorder) {
    recorder->Stop();
    summary.SetDroppedRows(recorder->dropped());
  }
  nlohmann::json out = summary.ToJson();
  out["mode"] = "hardware";
  out["middleware"] = std::string(bus::ToString(o.bus.middleware));
  out["domain"] = o.bus.domain_id;
  out["rt"] = rt;
  if (o.rt.enabled) out["rt"]["middleware_threads_raised"] = raised;
  out["wall_time_s"] = wall_s;
  out["board_run_over"] = gw.board_run_over();
  out["late_commands_dropped"] = fresh.dropped();
  out["link"] = gw.ToJson();
  return out;
}

}  // namespace riderless::plant
