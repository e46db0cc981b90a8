// Command arbitration with real processes, every vendor pairing (issues 11 and 24): hostile
// writers during a real-time run (a stronger claim, a flood, a forged source_id); a primary
// and a hot standby, the primary killed (kill -9) at a random moment or frozen (SIGSTOP) for
// 200 ms; controllers started in any order; and the failover time over many kills.
//
// A pairing is the plant's vendor and the controllers'. Missed periods are judged against
// the machine as in live_swap_test.cc: a period in which a CPU stood still for half of it is
// the machine's (riderless/process/stall_witness.h), and is reported, not held against the
// failover.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <filesystem>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "riderless/bus/bus.h"
#include "riderless/process/stall_witness.h"
#include "run_helpers.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
using process::Stall;
using process::StallWitness;

constexpr std::int64_t kPeriodNs = 10'000'000;

struct Pairing {
  const char* plant;
  const char* controllers;
};
constexpr Pairing kPairingList[kPairings] = {{"cyclonedds", "cyclonedds"},
                                             {"cyclonedds", "fastdds"},
                                             {"fastdds", "cyclonedds"},
                                             {"fastdds", "fastdds"}};

std::string Other(const std::string& mw) { return mw == "fastdds" ? "cyclonedds" : "fastdds"; }

std::vector<std::string> Controller(const std::string& domain, const std::string& mw,
                                    std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {BinDir() + "/riderless-controller", "--domain", domain,
                                   "--middleware", mw, "--json", "--rt"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

std::vector<std::string> Plant(const std::string& domain, const std::string& mw,
                               const std::string& duration, const std::string& record) {
  return {BinDir() + "/riderless-plant", "--scenario", "paper-controlled", "--mode", "realtime",
          "--domain", domain, "--middleware", mw, "--duration", duration, "--json", "--rt",
          "--record", record, "--record-legs"};
}

std::string Name(const ::testing::TestParamInfo<int>& info) {
  const Pairing& p = kPairingList[info.param];
  return std::string("plant_") + p.plant + "_controllers_" + p.controllers;
}

// The missed periods of `record` in [from_ns, to_ns), not counting those in a machine stall.
struct Misses {
  int missed = 0;
  int excused = 0;
};
Misses MissesWithin(const plant::Record& record, const std::vector<Stall>& stalls,
                    std::int64_t from_ns, std::int64_t to_ns) {
  Misses out;
  for (const plant::RecordedMiss& m : plant::MissedPeriods(record, kPeriodNs)) {
    const std::int64_t n = m.skipped ? m.periods_skipped : 1;
    const std::int64_t start = m.skipped ? m.start_ns + kPeriodNs : m.start_ns;
    if (start + kPeriodNs <= from_ns || start >= to_ns) continue;
    // The machine's if a CPU stood still for half a period in it (or in the period that
    // overran).
    if (process::LongestStallWithin(stalls, m.start_ns, m.start_ns + kPeriodNs) >= kPeriodNs / 2) {
      out.excused += static_cast<int>(n);
    } else {
      out.missed += static_cast<int>(n);
    }
  }
  return out;
}

// The source_id a controller said it has (its first log line).
std::uint32_t SourceIdOf(const Process& controller) {
  const std::string err = controller.Stderr();
  const auto at = err.find("source_id ");
  return at == std::string::npos ? 0 : static_cast<std::uint32_t>(std::stoul(err.substr(at + 10)));
}

// Which controller the plant says is in charge (PlantStatus.commander_source_id), as the test
// sees it on the bus.
class StatusWatch {
 public:
  explicit StatusWatch(const std::string& domain) {
    bus::BusOptions o;
    o.domain_id = std::stoi(domain);
    participant_ = bus::CreateParticipant(o);
    statuses_ = participant_->CreateReader<bus::PlantStatus>({1});
  }
  // The newest status's commander, waiting up to 1 s for one that names it.
  std::uint32_t InCharge() {
    bus::PlantStatus s;
    const auto end = std::chrono::steady_clock::now() + 1s;
    while (std::chrono::steady_clock::now() < end) {
      while (statuses_->Take(s)) latest_ = s.commander_source_id;
      if (latest_ != 0) return latest_;
      (void)statuses_->Wait(20ms);  // the Takes above see what came
    }
    return latest_;
  }

 private:
  std::unique_ptr<bus::Participant> participant_;
  std::unique_ptr<bus::Reader<bus::PlantStatus>> statuses_;
  std::uint32_t latest_ = 0;
};

// Each of `controllers` up (it said its source_id).
::testing::AssertionResult ControllersUp(const std::vector<Process*>& controllers) {
  return WaitUntil(
      [&] {
        for (const Process* c : controllers) {
          if (!Printed(*c, said::kControllerUp)) return false;
        }
        return true;
      },
      30s, "a controller never said it was up");
}

// Waits until the plant's handshake is done and its run begins.
::testing::AssertionResult RunStarted(const Process& plant) {
  return WaitUntil([&] { return Printed(plant, said::kPlantRunStarted); }, 30s,
                   "the plant never started its run");
}

// The one of `controllers` whose source_id is `id`, or null.
Process* WithId(const std::vector<Process*>& controllers, std::uint32_t id) {
  for (Process* c : controllers) {
    if (SourceIdOf(*c) == id) return c;
  }
  return nullptr;
}

class Ownership : public ::testing::TestWithParam<int> {
 protected:
  const Pairing& pairing() const { return kPairingList[GetParam()]; }
};

// The paper's controlled run with one controller and, a second into it, `hostile` (an
// ownership_probe intrude command line after the domain and middleware) from the other vendor
// than the plant's. Whatever it claims, the plant applies the controller's commands.
struct HostileRun {
  nlohmann::json plant, intruder;
  std::vector<plant::RecordRow> rows;
  std::string log, describe;
  std::uint32_t controller_source_id = 0;
};

HostileRun RunBesideAnImpostor(const Pairing& pairing, const std::string& domain,
                               const std::vector<std::string>& hostile) {
  HostileRun out;
  const std::string record = TempFile("hostile", ".csv");
  Process controller(Controller(domain, pairing.controllers));
  Process plant(Plant(domain, pairing.plant, "6", record));
  if (auto started = RunStarted(plant); !started) {
    out.describe = std::string(started.message()) + "\n" + plant.Describe() + controller.Describe();
    return out;
  }
  out.controller_source_id = SourceIdOf(controller);
  // Not synchronisation: the scenario, the intruder comes a second into the run (balanced).
  std::this_thread::sleep_for(1s);
  // The probe (the bus's QoS, the other vendor than the plant's), or a whole command line.
  std::vector<std::string> argv;
  if (hostile.empty() || hostile[0].front() != '/') {
    argv = {TestBinDir() + "/ownership_probe", "intrude", "--domain", domain, "--middleware",
            Other(pairing.plant)};
  }
  for (std::string a : hostile) {
    if (a == "{controller}") a = std::to_string(out.controller_source_id);
    if (a == "{domain}") a = domain;
    argv.push_back(a);
  }
  // A stock Cyclone DDS program finds the others through the shipped configuration (loopback).
  std::map<std::string, std::string> env;
  if (argv[0].ends_with("stock_cyclone_intruder")) {
    env["CYCLONEDDS_URI"] = "file://" + SourceDir() + "/deploy/dds/cyclonedds.xml";
  }
  Process intruder(argv, env);
  const int rc = plant.Wait(30s);
  intruder.Stop(SIGINT, 5s);
  controller.Stop(SIGINT, 5s);
  out.describe = plant.Describe() + intruder.Describe();
  if (rc != 0 || plant.StdoutLines().empty() || intruder.StdoutLines().empty()) return out;
  out.plant = nlohmann::json::parse(plant.StdoutLines().back());
  out.intruder = nlohmann::json::parse(intruder.StdoutLines().back());
  out.rows = ReadRecord(record);
  out.log = plant.Stdout() + plant.Stderr();
  std::filesystem::remove(record);
  return out;
}

// What the impostor changed: nothing the bicycle feels, and it is reported once.
void ExpectNothingChanged(const HostileRun& run, int min_answers) {
  const auto& p = run.plant;
  ASSERT_TRUE(p.is_object()) << run.describe;
  ASSERT_GT(run.intruder["answered"].get<int>(), min_answers)
      << "the intruder never saw the plant: " << run.intruder.dump();
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);
  EXPECT_LT(p["missing_commands"].get<int>(), 30) << p.dump(2);
  EXPECT_EQ(p["commander_changes"], 0) << p.dump(2);
  EXPECT_EQ(p["commander"]["source_id"], run.controller_source_id) << p.dump(2);
  // Never applied: no period held the intruder's +1.5 N·m.
  int at_limit = 0;
  for (const auto& r : run.rows) at_limit += std::abs(r.u_applied - 1.5) < 1e-9;
  EXPECT_LT(at_limit, 5) << "periods at the intruder's torque";
  // The controller's commands got through: the one in charge steered all of the run's periods
  // but a few (the arbiter's count has the handshake's periods too).
  const auto& a = p["arbitration"];
  EXPECT_GT(a["commander"].get<double>(), 0.97 * p["periods"].get<double>()) << a.dump(2);
  // Reported once, as disagreeing, naming it.
  EXPECT_GT(p["foreign_commands"].get<int>(), 50) << p.dump(2);
  ASSERT_EQ(p["foreign_writers"].size(), 1u) << p.dump(2);
  const std::string writer = p["foreign_writers"][0]["writer"];
  const std::string said = "command writer " + writer;
  EXPECT_NE(run.log.find(said), std::string::npos) << run.log;
  EXPECT_EQ(run.log.find(said, run.log.find(said) + 1), std::string::npos)
      << "said more than once:\n" << run.log;
}

// A writer claiming ten times the primary's strength, answering every State with +1.5 N·m.
TEST_P(Ownership, AForeignCommanderIsHeldBackCountedAndNeverApplied) {
  const std::string domain = std::to_string(kDomainOwnershipForeign + GetParam());
  const HostileRun run = RunBesideAnImpostor(
      pairing(), domain, {"--strength", "1000", "--torque", "1.5", "--id", "666", "--seconds", "20"});
  ExpectNothingChanged(run, 100);
  if (run.plant.is_object() && run.plant["foreign_writers"].size() == 1) {
    EXPECT_EQ(run.plant["foreign_writers"][0]["strength"], 1000) << run.plant.dump(2);
    EXPECT_EQ(run.plant["foreign_writers"][0]["source_id"], 666) << run.plant.dump(2);
  }
}

// The same at 10 kHz, claiming the controller's own source_id: a flood neither steers nor
// starves, and a forged source_id is no disguise (the plant keys writers by their GUID).
TEST_P(Ownership, AFloodUnderTheControllersSourceIdChangesNothing) {
  const std::string domain = std::to_string(kDomainOwnershipFlood + GetParam());
  const HostileRun run = RunBesideAnImpostor(
      pairing(), domain,
      {"--strength", "1000", "--torque", "1.5", "--id", "{controller}", "--rate", "10000",
       "--seconds", "20"});
  ExpectNothingChanged(run, 10000);
  if (run.plant.is_object() && run.plant["foreign_writers"].size() == 1) {
    EXPECT_TRUE(run.plant["foreign_writers"][0]["shares_source_id"].get<bool>())
        << run.plant.dump(2);
  }
}

// Issue 24's outsider exactly: Cyclone's C API on the project's IDL, a command writer with the
// QoS the topic had (EXCLUSIVE at strength 1000, the 15 ms deadline and lease), answering
// every State with +1.5 N·m. It does not even match the plant's SHARED reader; with the
// topic's QoS of now (shared, 15 ms deadline) it matches, and is held back like the probe.
TEST_P(Ownership, AStockCycloneOutsiderOfEitherOwnershipChangesNothing) {
  const std::string domain = std::to_string(kDomainOwnershipStock + GetParam());
  const std::string intruder = TestBinDir() + "/stock_cyclone_intruder";
  const HostileRun exclusive = RunBesideAnImpostor(pairing(), domain, {intruder, "{domain}", "20", "exclusive"});
  ASSERT_TRUE(exclusive.plant.is_object()) << exclusive.describe;
  EXPECT_EQ(exclusive.intruder["matched_readers"], 0) << exclusive.intruder.dump();
  EXPECT_GT(exclusive.intruder["answered"].get<int>(), 100) << exclusive.intruder.dump();
  EXPECT_FALSE(exclusive.plant["fallen"].get<bool>()) << exclusive.plant.dump(2);
  EXPECT_LT(exclusive.plant["missing_commands"].get<int>(), 30) << exclusive.plant.dump(2);
  EXPECT_EQ(exclusive.plant["commander_changes"], 0) << exclusive.plant.dump(2);
  EXPECT_EQ(exclusive.plant["foreign_commands"], 0) << exclusive.plant.dump(2);
  int at_limit = 0;
  for (const auto& r : exclusive.rows) at_limit += std::abs(r.u_applied - 1.5) < 1e-9;
  EXPECT_LT(at_limit, 5) << "periods at the outsider's torque";
  const HostileRun shared = RunBesideAnImpostor(pairing(), domain, {intruder, "{domain}", "20", "shared"});
  ASSERT_TRUE(shared.intruder.is_object()) << shared.describe;
  EXPECT_GE(shared.intruder["matched_readers"].get<int>(), 1) << shared.intruder.dump();
  ExpectNothingChanged(shared, 100);
}

// Kills (SIGKILL) or freezes (SIGSTOP, 200 ms) the primary at a random moment of the paper's
// controlled run with a standby beside it.
struct FailoverRun {
  nlohmann::json plant;
  plant::Record record;
  std::vector<Stall> stalls;
  std::int64_t fault_ns = 0;
  int victim_strength = 0;  ///< the controller in charge that was killed or frozen
  std::string describe;
};

FailoverRun RunWithFault(const Pairing& pairing, const std::string& domain, bool freeze,
                         unsigned seed) {
  FailoverRun out;
  const std::string record = TempFile(freeze ? "freeze" : "kill", ".csv");
  StallWitness witness;
  Process primary(Controller(domain, pairing.controllers));
  Process standby(Controller(domain, pairing.controllers, {"--standby"}));
  // Up before the plant starts; in which order the plant finds them is the plant's business
  // (the first to answer is in charge, the other stands by).
  if (auto up = ControllersUp({&primary, &standby}); !up) {
    out.describe = std::string(up.message()) + "\n" + primary.Describe() + standby.Describe();
    return out;
  }
  Process plant(Plant(domain, pairing.plant, "9", record));
  StatusWatch watch(domain);
  if (auto started = RunStarted(plant); !started) {
    out.describe = std::string(started.message()) + "\n" + plant.Describe();
    return out;
  }
  std::mt19937 rng(seed);
  // The fault between 2 and 7 s into the run.
  const auto at = std::chrono::milliseconds(2000 + std::uniform_int_distribution<>(0, 5000)(rng));
  std::this_thread::sleep_for(at);  // not synchronisation: the scenario's random moment
  if (!plant.Running()) {
    out.describe = plant.Describe();
    return out;
  }
  // The one in charge: the primary, unless a loaded machine had it miss a period already.
  Process* victim = WithId({&primary, &standby}, watch.InCharge());
  if (victim == nullptr) {
    out.describe = "no controller in charge\n" + plant.Describe();
    return out;
  }
  out.victim_strength = victim == &primary ? 100 : 50;
  out.fault_ns = bus::MonotonicNowNs();
  if (freeze) {
    ::kill(victim->pid(), SIGSTOP);
    std::this_thread::sleep_for(200ms);  // not synchronisation: the scenario's freeze
    ::kill(victim->pid(), SIGCONT);
  } else {
    victim->Kill();
  }
  const int rc = plant.Wait(30s);
  out.stalls = witness.Stop();
  standby.Stop(SIGINT, 5s);
  primary.Stop(SIGINT, 5s);
  out.describe = plant.Describe() + standby.Describe();
  if (rc != 0 || plant.StdoutLines().empty()) return out;
  out.plant = nlohmann::json::parse(plant.StdoutLines().back());
  out.record = plant::ReadRecordFile(record);
  std::filesystem::remove(record);
  return out;
}

// The takeovers of a run from the period of `from_ns` on (a machine under load may have the two
// swap before, when one of them misses a period).
std::vector<nlohmann::json> TakeoversAfter(const nlohmann::json& plant, std::int64_t from_ns) {
  std::vector<nlohmann::json> out;
  for (const auto& t : plant["takeovers"]) {
    // The period `from_ns` falls in included: a kill before the commander answered that
    // period's state hands it to the standby in that very period (seen: 1 kill in ~80).
    if (t["period_start_ns"].get<std::int64_t>() + kPeriodNs > from_ns) out.push_back(t);
  }
  return out;
}

TEST_P(Ownership, TheStandbyTakesOverWhenThePrimaryIsKilled) {
  const std::string domain = std::to_string(kDomainOwnershipKill + GetParam());
  const FailoverRun run = RunWithFault(pairing(), domain, false, std::random_device{}());
  ASSERT_TRUE(run.plant.is_object()) << run.describe;
  const auto& p = run.plant;
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);
  EXPECT_EQ(p["foreign_commands"], 0) << p.dump(2);
  // After the death of the one in charge the other is, for good.
  const int survivor = run.victim_strength == 100 ? 50 : 100;
  const auto after = TakeoversAfter(p, run.fault_ns);
  ASSERT_EQ(after.size(), 1u) << p.dump(2);
  EXPECT_EQ(after[0]["strength"], survivor) << p.dump(2);
  EXPECT_EQ(p["commander"]["strength"], survivor) << p.dump(2);
  EXPECT_LE(p["takeovers"].size(), 3u) << "the two swapped before the kill: " << p.dump(2);
  const std::int64_t at = after[0]["period_start_ns"].get<std::int64_t>();
  const Misses m = MissesWithin(run.record, run.stalls, run.fault_ns, at + kPeriodNs);
  std::printf("failover after %.1f ms: %d missed period(s), %d more in machine stalls\n",
              (at - run.fault_ns) / 1e6, m.missed, m.excused);
  // The standby answered the period the dead one did not: it steers that very period.
  EXPECT_LE(m.missed, 1) << p.dump(2);
}

TEST_P(Ownership, AFrozenPrimaryDoesNotFightTheStandby) {
  const std::string domain = std::to_string(kDomainOwnershipFreeze + GetParam());
  const FailoverRun run = RunWithFault(pairing(), domain, true, std::random_device{}());
  ASSERT_TRUE(run.plant.is_object()) << run.describe;
  const auto& p = run.plant;
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);
  EXPECT_EQ(p["foreign_commands"], 0) << p.dump(2);
  // The standby takes over once and keeps charge when the frozen one thaws, on every
  // pairing: the thawed one stands by (it is never foreign for being late or strong).
  const auto after = TakeoversAfter(p, run.fault_ns);
  ASSERT_GE(after.size(), 1u) << p.dump(2);
  const int frozen = run.victim_strength, other = frozen == 100 ? 50 : 100;
  // A later change is a failover of its own when the one in charge went unheard in a machine
  // stall just before it (the periods missed in the last few before the change, all in a
  // stall the witness saw): the plant then takes the standby's answer, as it should. Any
  // other later change is the thawed writer fighting, and fails.
  std::vector<nlohmann::json> changes = {after[0]};
  int in_stalls = 0;
  for (std::size_t k = 1; k < after.size(); ++k) {
    const std::int64_t at = after[k]["period_start_ns"].get<std::int64_t>();
    const Misses m = MissesWithin(run.record, run.stalls, at - 4 * kPeriodNs, at + kPeriodNs);
    if (m.excused > 0 && m.missed == 0) {
      ++in_stalls;
    } else {
      changes.push_back(after[k]);
    }
  }
  if (in_stalls > 0) std::printf("%d later change(s) of writer after the one in charge went unheard in a machine stall\n", in_stalls);
  EXPECT_EQ(changes.size(), 1u) << p.dump(2);
  EXPECT_EQ(after[0]["strength"], other) << p.dump(2);
  // Who is in charge at the end: the last change's writer.
  EXPECT_EQ(p["commander"]["strength"], after.back()["strength"]) << p.dump(2);
  if (in_stalls == 0) {
    EXPECT_EQ(p["commander"]["strength"], other) << p.dump(2);
  }
  // The thawed one stands by, vetted again.
  ASSERT_EQ(p["standbys"].size(), 1u) << p.dump(2);
  EXPECT_EQ(p["standbys"][0]["standing"].get<std::string>(), "vetted standby") << p.dump(2);
}

// Controllers joining in another order than "both before the plant": `first` before the
// plant (empty: none), `late` 3 s into the run, then the one in charge killed 3 s after that.
// Whoever comes, the first to answer is in charge, the others stand by vetted, nobody is
// foreign, and the kill goes to the one standing by without a missed period.
struct OrderRun {
  nlohmann::json plant;
  plant::Record record;
  std::vector<Stall> stalls;
  std::int64_t kill_ns = 0;
  std::uint32_t first_source_id = 0, late_source_id = 0, killed_source_id = 0;
  std::string describe;
};

OrderRun RunInOrder(const Pairing& pairing, const std::string& domain,
                    const std::vector<std::string>& first, const std::vector<std::string>& late) {
  OrderRun out;
  const std::string record = TempFile("order", ".csv");
  StallWitness witness;
  std::unique_ptr<Process> early;
  if (first != std::vector<std::string>{"none"}) {
    early = std::make_unique<Process>(Controller(domain, pairing.controllers, first));
    if (auto up = ControllersUp({early.get()}); !up) {
      out.describe = std::string(up.message()) + "\n" + early->Describe();
      return out;
    }
  }
  Process plant(Plant(domain, pairing.plant, "10", record));
  StatusWatch watch(domain);
  std::unique_ptr<Process> joiner;
  if (!early) {
    // Not synchronisation: the scenario, the plant waiting 3 s for its first controller.
    std::this_thread::sleep_for(3s);
    early = std::make_unique<Process>(Controller(domain, pairing.controllers));
  }
  if (auto started = RunStarted(plant); !started) {
    out.describe = std::string(started.message()) + "\n" + plant.Describe() + early->Describe();
    return out;
  }
  out.first_source_id = SourceIdOf(*early);
  // Not synchronisation: the scenario, the second controller 3 s into the run.
  std::this_thread::sleep_for(3s);
  joiner = std::make_unique<Process>(Controller(domain, pairing.controllers, late));
  if (auto up = ControllersUp({joiner.get()}); !up) {
    out.describe = std::string(up.message()) + "\n" + joiner->Describe();
    return out;
  }
  out.late_source_id = SourceIdOf(*joiner);
  // Not synchronisation: the scenario, the kill 3 s after the second controller came.
  std::this_thread::sleep_for(3s);
  Process* victim = WithId({early.get(), joiner.get()}, watch.InCharge());
  if (victim == nullptr || !plant.Running()) {
    out.describe = "no controller in charge before the kill\n" + plant.Describe();
    return out;
  }
  out.killed_source_id = SourceIdOf(*victim);
  out.kill_ns = bus::MonotonicNowNs();
  victim->Kill();
  const int rc = plant.Wait(30s);
  out.stalls = witness.Stop();
  early->Stop(SIGINT, 5s);
  joiner->Stop(SIGINT, 5s);
  out.describe = plant.Describe() + early->Describe() + joiner->Describe();
  if (rc != 0 || plant.StdoutLines().empty()) return out;
  out.plant = nlohmann::json::parse(plant.StdoutLines().back());
  out.record = plant::ReadRecordFile(record);
  std::filesystem::remove(record);
  return out;
}

void ExpectOneInChargeAndAFailoverWithoutAMiss(const OrderRun& run) {
  ASSERT_TRUE(run.plant.is_object()) << run.describe;
  const auto& p = run.plant;
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);
  EXPECT_EQ(p["foreign_commands"], 0) << p.dump(2);
  EXPECT_TRUE(p["foreign_writers"].empty()) << p.dump(2);
  // The first to answer took charge and kept it until the kill: the late one stood by.
  EXPECT_EQ(run.killed_source_id, run.first_source_id) << p.dump(2);
  const auto before = TakeoversAfter(p, 0);
  std::vector<nlohmann::json> after = TakeoversAfter(p, run.kill_ns);
  EXPECT_EQ(before.size(), after.size()) << "charge moved before the kill: " << p.dump(2);
  ASSERT_GE(after.size(), 1u) << p.dump(2);
  EXPECT_EQ(after[0]["source_id"], run.late_source_id) << p.dump(2);
  EXPECT_EQ(p["commander"]["source_id"], run.late_source_id) << p.dump(2);
  const std::int64_t at = after[0]["period_start_ns"].get<std::int64_t>();
  const Misses m = MissesWithin(run.record, run.stalls, run.kill_ns, at + kPeriodNs);
  std::printf("failover after %.1f ms: %d missed period(s), %d more in machine stalls\n",
              (at - run.kill_ns) / 1e6, m.missed, m.excused);
  EXPECT_LE(m.missed, 1) << p.dump(2);
}

// Issue 24's sequence: the standby started first, then the plant, the primary 3 s into the
// run with the plain command line, and the standby (in charge: it was first) killed 3 s
// after that. Before, a Fast DDS plant counted the primary as foreign and the bicycle fell.
TEST_P(Ownership, AStandbyFirstAndAPrimaryLateMakeOnePair) {
  const std::string domain = std::to_string(kDomainOwnershipStandbyFirst + GetParam());
  ExpectOneInChargeAndAFailoverWithoutAMiss(RunInOrder(pairing(), domain, {"--standby"}, {}));
}

// The plant first, waiting for a controller; the primary 3 s later; a standby 3 s into the
// run; the primary killed 3 s after that.
TEST_P(Ownership, ThePlantFirstAndTheControllersAfterMakeOnePair) {
  const std::string domain = std::to_string(kDomainOwnershipPlantFirst + GetParam());
  ExpectOneInChargeAndAFailoverWithoutAMiss(RunInOrder(pairing(), domain, {"none"}, {"--standby"}));
}

// The failover time: periods from the death of the one in charge to the first standby
// command applied, over 20 kills in one run. Each time the controller in charge is killed
// and restarted at once with the plain command line (a primary's), as an operator's service
// manager would: it joins as a standby, and the next kill hits the next one in charge.
TEST_P(Ownership, FailoverTimeOverTwentyKills) {
  constexpr int kKills = 20;
  const std::string domain = std::to_string(kDomainFailoverTime + GetParam());
  const std::string record = TempFile("failover", ".csv");
  StallWitness witness;
  std::vector<std::unique_ptr<Process>> controllers;
  auto start = [&](std::vector<std::string> extra) {
    controllers.push_back(
        std::make_unique<Process>(Controller(domain, pairing().controllers, std::move(extra))));
  };
  start({});
  start({"--standby"});
  ASSERT_TRUE(ControllersUp({controllers[0].get(), controllers[1].get()}))
      << controllers[0]->Describe() << controllers[1]->Describe();
  Process plant(Plant(domain, pairing().plant, std::to_string(kKills * 1.5 + 4), record));
  StatusWatch watch(domain);
  ASSERT_TRUE(RunStarted(plant)) << plant.Describe();
  // Not synchronisation: the scenario, the first kill 2 s into the run.
  std::this_thread::sleep_for(2s);
  std::vector<std::int64_t> kills;
  for (int k = 0; k < kKills; ++k) {
    ASSERT_TRUE(plant.Running()) << plant.Describe();
    std::vector<Process*> alive;
    for (auto& c : controllers) {
      if (c->Running()) alive.push_back(c.get());
    }
    Process* victim = WithId(alive, watch.InCharge());
    ASSERT_NE(victim, nullptr) << "no controller in charge before kill " << k;
    const auto killed = std::chrono::steady_clock::now();
    kills.push_back(bus::MonotonicNowNs());
    victim->Kill();
    start({});  // the plain command line: it stands by
    // Up (and named: WithId finds it by its source_id) before it may be the one in charge.
    ASSERT_TRUE(WaitUntil([&] { return Printed(*controllers.back(), said::kControllerUp); }, 30s,
                          "the restarted controller never said it was up"))
        << controllers.back()->Describe();
    // Not synchronisation: the kills' pace, one every 1.5 s (the plant's duration counts on it).
    std::this_thread::sleep_until(killed + 1500ms);
  }
  ASSERT_EQ(plant.Wait(30s), 0) << plant.Describe();
  const std::vector<Stall> stalls = witness.Stop();
  for (auto& c : controllers) {
    if (c->Running()) c->Stop(SIGINT, 5s);
  }
  const auto p = nlohmann::json::parse(plant.StdoutLines().back());
  const plant::Record rec = plant::ReadRecordFile(record);
  std::filesystem::remove(record);
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_EQ(p["foreign_commands"], 0) << p.dump(2);
  std::vector<int> periods, missed;
  int excused = 0;
  for (int k = 0; k < kKills; ++k) {
    const auto after = TakeoversAfter(p, kills[k]);
    ASSERT_FALSE(after.empty()) << "no takeover after kill " << k << ": " << p.dump(2);
    const std::int64_t at = after[0]["period_start_ns"].get<std::int64_t>();
    if (k + 1 < kKills) {
      ASSERT_LT(at, kills[k + 1]) << "kill " << k << ": " << p.dump(2);
    }
    periods.push_back(std::max(0, static_cast<int>((at - kills[k] + kPeriodNs - 1) / kPeriodNs)));
    const Misses m = MissesWithin(rec, stalls, kills[k], at);
    missed.push_back(m.missed);
    excused += m.excused;
    EXPECT_LE(m.missed, 1) << "kill " << k << ", takeovers from then on: " << nlohmann::json(after).dump();
  }
  auto p50 = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("failover, plant %s, controllers %s, %d kills: periods from death to the first "
              "standby command applied p50 %d max %d; missed periods p50 %d max %d (%d more "
              "in machine stalls)\n",
              pairing().plant, pairing().controllers, kKills, p50(periods),
              *std::max_element(periods.begin(), periods.end()), p50(missed),
              *std::max_element(missed.begin(), missed.end()), excused);
  EXPECT_EQ(p50(missed), 0);
  std::printf("per kill (periods to takeover/missed):");
  for (int k = 0; k < kKills; ++k) std::printf(" %d/%d", periods[k], missed[k]);
  std::printf("\n");
}

INSTANTIATE_TEST_SUITE_P(Pairings, Ownership, ::testing::Range(0, kPairings), Name);

}  // namespace
}  // namespace riderless::testing
