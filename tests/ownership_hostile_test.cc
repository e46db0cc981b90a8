// Impostors beside the paper's controlled run, every vendor pairing (issue 24): a writer
// claiming strength 1000, a 10 kHz flood under the controller's own source_id, and a stock
// Cyclone DDS outsider with the topic's old EXCLUSIVE QoS and with its QoS of now. While the
// controller answers, none changes the applied torque or who is in charge.

#include "ownership_helpers.h"

namespace riderless::testing {
namespace {

using namespace ownership;
using namespace std::chrono_literals;

class Impostor : public ::testing::TestWithParam<int> {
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
TEST_P(Impostor, AForeignCommanderIsHeldBackCountedAndNeverApplied) {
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
TEST_P(Impostor, AFloodUnderTheControllersSourceIdChangesNothing) {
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
TEST_P(Impostor, AStockCycloneOutsiderOfEitherOwnershipChangesNothing) {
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

INSTANTIATE_TEST_SUITE_P(Pairings, Impostor, ::testing::Range(0, kPairings), Name);

}  // namespace
}  // namespace riderless::testing
