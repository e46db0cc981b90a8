// DDS Security through real processes (issue 12): a deployment made by `riderless security
// init`, the paper's controlled run secure on two hosts (network namespaces) in every vendor
// pairing, what an attacker without credentials and one with the wrong identity achieve
// (nothing), files that stop a process at start, and the upstream limit the identity names
// work around.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "netns.h"
#include "pairings.h"
#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// One deployment for the whole binary, made the way docs/security.md says.
class Deployment {
 public:
  static const std::string& Dir() {
    static Deployment d;
    return d.dir_;
  }

 private:
  Deployment() : dir_(TempFile("security", "")) {
    Process init({BinDir() + "/riderless", "security", "init", dir_});
    if (init.Wait(60s) != 0) throw std::runtime_error("security init failed: " + init.Describe());
  }
  ~Deployment() { fs::remove_all(dir_); }
  std::string dir_;
};

// A copy of the deployment to damage.
std::string CopyOfDeployment(const std::string& tag) {
  const std::string copy = TempFile("security-" + tag, "");
  fs::copy(Deployment::Dir(), copy, fs::copy_options::recursive);
  return copy;
}

nlohmann::json LastJson(const Process& p) {
  const auto lines = p.StdoutLines();
  if (lines.empty()) return nullptr;
  return nlohmann::json::parse(lines.back(), nullptr, false);
}

std::string Gains() { return SourceDir() + "/gains/schedules/paper-prototype.json"; }

class SecureClosedLoop : public ::testing::TestWithParam<Pairing> {};

// The paper's controlled run, lockstep, the plant on host A with `plant_dir`'s files and the
// controller on host B with `controller_dir`'s; the plant's and the controller's summaries,
// after checking that the bicycle stayed up with no command missing.
std::pair<nlohmann::json, nlohmann::json> SecureLoopOnTwoHosts(
    const NetnsPair& hosts, const Pairing& p, const std::string& domain,
    const std::string& plant_dir, const std::string& controller_dir) {
  Process controller(hosts.InB({BinDir() + "/riderless-controller", "--middleware", p.second,
                                "--domain", domain, "--interface", NetnsPair::kAddressB,
                                "--peers", NetnsPair::kAddressA, "--security", controller_dir,
                                "--json", "--gains", Gains()}));
  Process plant(hosts.InA({BinDir() + "/riderless-plant", "--middleware", p.first, "--domain",
                           domain, "--interface", NetnsPair::kAddressA, "--peers",
                           NetnsPair::kAddressB, "--security", plant_dir, "--scenario",
                           "paper-controlled", "--mode", "lockstep", "--json",
                           "--wait-for-controller", "30"}));
  EXPECT_EQ(plant.Wait(90s), 0) << plant.Describe() << controller.Describe();
  EXPECT_EQ(controller.Stop(SIGINT, 5s), 0) << controller.Describe();
  const auto j = LastJson(plant);
  if (!j.is_object()) return {j, LastJson(controller)};
  EXPECT_FALSE(j["fallen"].get<bool>()) << j.dump(2);
  EXPECT_EQ(j["missing_commands"], 0) << j.dump(2);
  return {j, LastJson(controller)};
}

TEST_P(SecureClosedLoop, PlantAndControllerOnTwoHostsBalanceTheBicycle) {
  if (!NetnsPair::Available()) GTEST_SKIP() << "needs root for network namespaces";
  const Pairing p = GetParam();
  NetnsPair hosts("sec" + std::to_string(p.index));
  const auto [j, c] = SecureLoopOnTwoHosts(hosts, p, std::to_string(kDomainSecureClosedLoop + p.index),
                                           Deployment::Dir(), Deployment::Dir());
  ASSERT_TRUE(j.is_object() && c.is_object());
  EXPECT_LT(std::abs(j["phi_final_rad"].get<double>()), 0.2 * kDeg);
  EXPECT_GE(c["commands"].get<int>(), 1050) << c.dump(2);
}

INSTANTIATE_TEST_SUITE_P(Pairings, SecureClosedLoop, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "plant_", "controller_");
});

// The bicycle runs on a secure bus (plant on Fast DDS in one namespace, controller on
// Cyclone DDS in the other) while, beside each of them, a participant without credentials
// floods full-torque commands and a gain schedule and listens for states and acks, and an
// authenticated participant with the monitor's identity tries the same.
TEST(SecurityAttacks, IntrudersReadNothingAndChangeNothing) {
  if (!NetnsPair::Available()) GTEST_SKIP() << "needs root for network namespaces";
  NetnsPair hosts("secatk");
  const std::string domain = std::to_string(kDomainSecureAttacks);
  const std::string& dir = Deployment::Dir();
  auto bus = [&](const char* mw, const char* self, const char* peer) {
    return std::vector<std::string>{"--middleware", mw, "--domain", domain, "--interface", self,
                                    "--peers", peer};
  };
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  // Several participants on host A: they find each other through A's own address.
  const std::string both = std::string(NetnsPair::kAddressA) + "," + NetnsPair::kAddressB;
  const auto in_a = bus("fastdds", NetnsPair::kAddressA, both.c_str());
  const auto in_b = bus("cyclonedds", NetnsPair::kAddressB, both.c_str());
  Process controller(hosts.InB(with({BinDir() + "/riderless-controller", "--security", dir,
                                     "--json", "--gains", Gains()}, in_b)));
  Process plant(hosts.InA(with({BinDir() + "/riderless-plant", "--security", dir, "--scenario",
                                "paper-controlled", "--duration", "8", "--json",
                                "--wait-for-controller", "30"}, in_a)));
  const std::string probe = TestBinDir() + "/bus_probe";
  // Without credentials, on both vendors, beside each service.
  Process plain_a(hosts.InA(with({probe, "intrude", "--seconds", "6"},
                                 bus("cyclonedds", NetnsPair::kAddressA, both.c_str()))));
  Process plain_b(hosts.InB(with({probe, "intrude", "--seconds", "6"},
                                 bus("fastdds", NetnsPair::kAddressB, both.c_str()))));
  // Authenticated, but the monitor may not command nor push gains.
  Process monitor_id(hosts.InA(with({probe, "intrude", "--seconds", "6", "--security", dir,
                                     "--identity", "monitor"}, in_a)));
  Process push_plain(hosts.InA(with({BinDir() + "/riderless-gains", "push", Gains(), "--timeout", "5"}, in_a)));
  Process push_monitor(hosts.InA(with({BinDir() + "/riderless-gains", "push", Gains(), "--timeout",
                                       "5", "--security", dir, "--identity", "monitor"}, in_a)));

  for (Process* p : {&plain_a, &plain_b, &monitor_id}) {
    ASSERT_EQ(p->Wait(30s), 0) << p->Describe();
  }
  for (Process* p : {&plain_a, &plain_b}) {
    const auto j = LastJson(*p);
    EXPECT_EQ(j["command_writer"], "created") << j.dump();  // a plain participant may write...
    EXPECT_GT(j["commands_written"].get<int>(), 100) << j.dump();
    EXPECT_EQ(j["command_readers_matched"], 0) << j.dump();  // ...to no one
    EXPECT_EQ(j["gains_readers_matched"], 0) << j.dump();
    EXPECT_EQ(j["states_received"], 0) << j.dump();
    EXPECT_EQ(j["acks_received"], 0) << j.dump();
  }
  const auto m = LastJson(monitor_id);
  EXPECT_NE(m["command_writer"].get<std::string>().find("refused"), std::string::npos) << m.dump();
  EXPECT_NE(m["gains_writer"].get<std::string>().find("refused"), std::string::npos) << m.dump();
  EXPECT_GT(m["states_received"].get<int>(), 0) << m.dump();  // it is on the bus: it may read
  // Pushes: no acknowledgement without credentials (exit 3); the monitor may not write gains.
  EXPECT_EQ(push_plain.Wait(30s), 3) << push_plain.Describe();
  EXPECT_NE(push_monitor.Wait(30s), 0) << push_monitor.Describe();
  EXPECT_NE(push_monitor.Stderr().find("riderless/gains"), std::string::npos) << push_monitor.Describe();
  // The operator may (the positive control: pushes do reach this controller).
  Process push_operator(hosts.InA(with({BinDir() + "/riderless-gains", "push", Gains(),
                                        "--timeout", "10", "--security", dir}, in_a)));
  const int operator_rc = push_operator.Wait(30s);
  EXPECT_TRUE(operator_rc == 0 || operator_rc == 1) << push_operator.Describe();  // acknowledged

  ASSERT_EQ(plant.Wait(60s), 0) << plant.Describe() << controller.Describe();
  EXPECT_EQ(controller.Stop(SIGINT, 5s), 0) << controller.Describe();
  const auto j = LastJson(plant);
  EXPECT_FALSE(j["fallen"].get<bool>()) << j.dump(2);
  EXPECT_LT(std::abs(j["phi_final_rad"].get<double>()), 0.5 * kDeg) << j.dump(2);
  EXPECT_LT(j["u_max_abs_Nm"].get<double>(), 1.0) << j.dump(2);  // never the intruders' 1.5
  const auto c = LastJson(controller);
  int bus_swaps = 0;
  for (const auto& s : c["swaps"]) bus_swaps += s["source"].get<std::string>().rfind("push ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(bus_swaps, 1) << c.dump(2);  // the operator's push, and only that one
}

// One line on stderr naming the file and the fault, exit code 2, for every process.
void ExpectRefused(const std::vector<std::string>& argv, const std::string& file,
                   const std::string& fault) {
  Process p(argv);
  EXPECT_EQ(p.Wait(30s), 2) << p.Describe();
  const std::string err = p.Stderr();
  EXPECT_NE(err.find(file + ": " + fault), std::string::npos) << p.Describe();
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << p.Describe();
}

TEST(SecurityRefusals, TamperedPermissionsStopEveryProcessAtStart) {
  const std::string dir = CopyOfDeployment("tampered");
  const std::string canonical = fs::canonical(dir).string();
  for (const char* vendor : {"fastdds", "cyclonedds"}) {
    // The plant grants itself the right to write commands: one word changed after signing.
    const std::string perm = dir + "/plant/" + vendor + "/permissions.p7s";
    std::ifstream in(perm);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string doc = ss.str();
    const auto at = doc.find("riderless/state", doc.find("<publish>"));  // S/MIME text: CRLF
    ASSERT_NE(at, std::string::npos);
    doc.replace(at, 15, "riderless/comma");
    std::ofstream(perm, std::ios::trunc) << doc;
    const std::string domain = std::to_string(kDomainSecureRefusals);
    ExpectRefused({BinDir() + "/riderless-plant", "--middleware", vendor, "--domain", domain,
                   "--security", dir, "--scenario", "paper-controlled"},
                  canonical + "/plant/" + vendor + "/permissions.p7s", "signature does not verify");
    ExpectRefused({BinDir() + "/riderless", "run", "--plant-middleware", vendor, "--domain", domain,
                   "--security", dir},
                  canonical + "/plant/" + vendor + "/permissions.p7s", "signature does not verify");
  }
  // The controller's files are intact: only the plant is refused.
  Process check({BinDir() + "/riderless", "security", "check", dir, "--json"});
  EXPECT_EQ(check.Wait(30s), 1) << check.Describe();
  for (const auto& id : LastJson(check)["identities"]) {
    EXPECT_EQ(id["ok"].get<bool>(), id["identity"] != "plant") << id.dump();
  }
  fs::remove_all(dir);
}

TEST(SecurityRefusals, ExpiredCertificatesAndMissingFilesStopEveryProcessAtStart) {
  const std::string dir = TempFile("security-expired", "");
  Process init({BinDir() + "/riderless", "security", "init", dir, "--not-before", "2020-01-01",
                "--days", "30"});
  ASSERT_EQ(init.Wait(60s), 0) << init.Describe();
  const std::string canonical = fs::canonical(dir).string();
  const std::string domain = std::to_string(kDomainSecureRefusals);
  // The CAs expired with the identities; the first file checked says so.
  ExpectRefused({BinDir() + "/riderless-controller", "--middleware", "fastdds", "--domain", domain,
                 "--security", dir},
                canonical + "/identity_ca.pem", "CA certificate expired on 2020-01-31");
  ExpectRefused({BinDir() + "/riderless-monitor", "--middleware", "cyclonedds", "--domain", domain,
                 "--security", dir},
                canonical + "/identity_ca.pem", "CA certificate expired on 2020-01-31");
  // An identity certificate expired under valid CAs.
  const std::string mixed = CopyOfDeployment("expired-cert");
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) {
    fs::copy_file(dir + "/controller/cyclonedds/" + f, mixed + "/controller/cyclonedds/" + f,
                  fs::copy_options::overwrite_existing);
  }
  const std::string mixed_canonical = fs::canonical(mixed).string();
  ExpectRefused({BinDir() + "/riderless-controller", "--middleware", "cyclonedds", "--domain",
                 domain, "--security", mixed},
                mixed_canonical + "/controller/cyclonedds/cert.pem", "certificate expired on 2020-01-31");
  // A file missing, a directory that is none, an environment variable as good as the option.
  fs::remove(mixed + "/monitor/fastdds/key.pem");
  ExpectRefused({BinDir() + "/riderless-monitor", "--middleware", "fastdds", "--domain", domain,
                 "--security", mixed},
                mixed_canonical + "/monitor/fastdds/key.pem", "missing or unreadable");
  Process env_refused({BinDir() + "/riderless-monitor", "--middleware", "fastdds", "--domain", domain},
                      {{"RIDERLESS_SECURITY", mixed}});
  EXPECT_EQ(env_refused.Wait(30s), 2) << env_refused.Describe();
  ExpectRefused({BinDir() + "/riderless-plant", "--domain", domain, "--security", dir + "/nowhere",
                 "--scenario", "paper-controlled"},
                dir + "/nowhere", "no such directory");
  fs::remove_all(dir);
  fs::remove_all(mixed);
}

// Issue 27: fail closed. With --require-security (or RIDERLESS_REQUIRE_SECURITY=1, as a unit
// file would set it) and no security files, every service and `riderless run` refuses to
// start, exit 2 with one line; with the files, the same flag starts as usual.
TEST(SecurityRefusals, RequiredSecurityWithoutFilesStopsEveryServiceAtStart) {
  const std::string domain = std::to_string(kDomainSecureRefusals);
  const std::vector<std::vector<std::string>> services = {
      {BinDir() + "/riderless-plant", "--scenario", "paper-controlled"},
      {BinDir() + "/riderless-controller"},
      {BinDir() + "/riderless-monitor"},
      {BinDir() + "/riderless-bench", "--cycles", "10"},
      {BinDir() + "/riderless", "run", "--mode", "lockstep"}};
  for (const auto& service : services) {
    for (const bool by_env : {false, true}) {
      std::vector<std::string> argv = service;
      argv.insert(argv.end(), {"--domain", domain});
      if (!by_env) argv.push_back("--require-security");
      Process p(argv, by_env ? std::map<std::string, std::string>{{"RIDERLESS_REQUIRE_SECURITY", "1"}}
                             : std::map<std::string, std::string>{});
      EXPECT_EQ(p.Wait(30s), 2) << p.Describe();
      const std::string err = p.Stderr();
      EXPECT_NE(err.find("--require-security: security is required"), std::string::npos)
          << p.Describe();
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << p.Describe();
    }
  }
  Process secure({BinDir() + "/riderless-monitor", "--domain", domain, "--require-security",
                  "--security", Deployment::Dir(), "--json"});
  std::this_thread::sleep_for(2s);  // not synchronisation: long enough to have refused
  EXPECT_TRUE(secure.Running()) << secure.Describe();
  secure.Stop(SIGINT, 5s);
}

// The upstream limit (Fast DDS 2.9.1 starting the handshake with Cyclone DDS 0.10.2 fails)
// and how the identity names avoid it: the same two processes, once with the certificates
// `security init` made for each vendor (Cyclone DDS's subject sorts first), once with the two
// swapped (Fast DDS's sorts first).
TEST(MixedVendorHandshake, WorksWhenCycloneStartsAndFailsWhenFastDoes) {
  const std::string swapped = CopyOfDeployment("swapped");
  fs::rename(swapped + "/bench/fastdds", swapped + "/bench/saved");
  fs::rename(swapped + "/bench/cyclonedds", swapped + "/bench/fastdds");
  fs::rename(swapped + "/bench/saved", swapped + "/bench/cyclonedds");
  int index = 0;
  for (const auto& [dir, should_work] : {std::pair{Deployment::Dir(), true}, std::pair{swapped, false}}) {
    const std::string domain = std::to_string(kDomainSecureHandshakeOrder + index++);
    const std::vector<std::string> common = {"--domain", domain, "--security", dir, "--identity",
                                             "bench", "--any-handshake-tier", "--seconds", "12"};
    std::vector<std::string> pong = {TestBinDir() + "/bus_probe", "pong", "--middleware", "cyclonedds"};
    std::vector<std::string> ping = {TestBinDir() + "/bus_probe", "ping", "--middleware", "fastdds",
                                     "--count", "100", "--period-ms", "5"};
    pong.insert(pong.end(), common.begin(), common.end());
    ping.insert(ping.end(), common.begin(), common.end());
    Process pong_p(pong);
    Process ping_p(ping);
    const int rc = ping_p.Wait(40s);
    pong_p.Stop(SIGINT, 5s);
    const auto j = LastJson(ping_p);
    if (should_work) {
      EXPECT_EQ(rc, 0) << ping_p.Describe();
      EXPECT_GT(j.value("samples", 0), 50) << ping_p.Describe();
    } else {
      EXPECT_EQ(rc, 1) << ping_p.Describe();
      EXPECT_EQ(j.value("error", ""), "no answer from pong") << ping_p.Describe();
    }
  }
  fs::remove_all(swapped);
}

// Issue 27: a fresh `security init` works at once west and east of UTC. Fast DDS 2.9 reads the
// permissions' validity as local time (services/security/src/documents.h, kZoneSlack): a
// directory made in the same minute used to be refused by every Fast DDS participant in UTC-8
// for 8 hours. The bench's ping and pong in all four pairings, each zone with its own TZ
// (POSIX zone strings, so that no time zone database is needed).
TEST(SecurityTimeZones, AFreshInitWorksAtOnceInEveryZoneAndPairing) {
  const std::string dir = TempFile("security-zones", "");
  Process init({BinDir() + "/riderless", "security", "init", dir});
  ASSERT_EQ(init.Wait(60s), 0) << init.Describe();
  int index = 0;
  for (const char* tz : {"XST8", "UTC0", "JST-9"}) {  // UTC-8, UTC, UTC+9
    Process p({BinDir() + "/riderless-bench", "--domain",
               std::to_string(kDomainSecureTimeZones + index++), "--all-pairings", "--cycles",
               "50", "--period-ms", "2", "--no-baselines", "--no-stall-witness", "--quiet",
               "--json", "--security", dir},
              {{"TZ", tz}});
    ASSERT_EQ(p.Wait(120s), 0) << "TZ=" << tz << ": " << p.Describe();
    const auto j = LastJson(p);
    ASSERT_TRUE(j.contains("runs")) << "TZ=" << tz << ": " << p.Describe();
    EXPECT_EQ(j["runs"].size(), 4u) << "TZ=" << tz << ": " << j.dump();
    for (const auto& run : j["runs"]) {
      EXPECT_EQ(run["cycles"], 50) << "TZ=" << tz << ": " << run["pairing"];
    }
  }
  fs::remove_all(dir);
}

// Issue 27: a key per host. `security bundle` gives each host only its own identity: the
// plant's host and the controller's (two network namespaces) each get a bundle, hold no
// other identity's key and no CA key, and balance the bicycle (mixed vendors); a bundle
// does not let its host run as anyone else.
TEST(SecurityBundles, EachHostHoldsOnlyItsOwnIdentityAndTheLoopRuns) {
  if (!NetnsPair::Available()) GTEST_SKIP() << "needs root for network namespaces";
  const std::string base = TempFile("security-bundles", "");
  fs::create_directories(base);
  const std::string plant_dir = base + "/plant-host", controller_dir = base + "/controller-host";
  for (const auto& [identity, out] : {std::pair{"plant", plant_dir}, std::pair{"controller", controller_dir}}) {
    Process b({BinDir() + "/riderless", "security", "bundle", Deployment::Dir(), identity, "--out", out});
    ASSERT_EQ(b.Wait(30s), 0) << b.Describe();
    std::vector<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      if (e.is_regular_file()) files.push_back(fs::relative(e.path(), out).string());
    }
    std::sort(files.begin(), files.end());
    const std::string id(identity);
    std::vector<std::string> expected = {
        "governance.p7s",          "identity_ca.pem",           "permissions_ca.pem",
        id + "/cyclonedds/cert.pem", id + "/cyclonedds/key.pem", id + "/cyclonedds/permissions.p7s",
        id + "/fastdds/cert.pem",    id + "/fastdds/key.pem",    id + "/fastdds/permissions.p7s"};
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(files, expected);
  }
  const std::string domain = std::to_string(kDomainSecureBundles);
  // The plant's host cannot be the controller.
  Process wrong({BinDir() + "/riderless-controller", "--domain", domain, "--security", plant_dir});
  EXPECT_EQ(wrong.Wait(30s), 2) << wrong.Describe();
  EXPECT_NE(wrong.Stderr().find("no identity 'controller'"), std::string::npos) << wrong.Describe();

  NetnsPair hosts("bun");
  const auto [j, c] = SecureLoopOnTwoHosts(hosts, Pairing{"cyclonedds", "fastdds", 3}, domain,
                                           plant_dir, controller_dir);
  EXPECT_TRUE(j.is_object() && c.is_object());
  fs::remove_all(base);
}

// Issue 27: revocation. A controller's host is lost: `security revoke` puts its certificates on
// the identity CA's list. The lost host's old bundle (made before, without the list) still
// starts its controller, but the plant and the standby, started with the list, refuse it as a
// peer: the bicycle is balanced by the standby, and the revoked controller never sees a
// state. With the list in its own directory the revoked identity does not start at all.
class SecureRevocation : public ::testing::TestWithParam<Pairing> {};

TEST_P(SecureRevocation, ARevokedControllerCannotJoinAndTheStandbyBalances) {
  const Pairing p = GetParam();
  const std::string base = TempFile("security-revoke", "");
  const std::string dir = base + "/deployment", lost = base + "/lost-host";
  fs::create_directories(base);
  for (const std::vector<std::string>& step :
       {std::vector<std::string>{"init", dir}, {"bundle", dir, "controller", "--out", lost},
        {"revoke", dir, "controller"}}) {
    std::vector<std::string> argv = {BinDir() + "/riderless", "security"};
    argv.insert(argv.end(), step.begin(), step.end());
    Process s(argv);
    ASSERT_EQ(s.Wait(60s), 0) << s.Describe();
  }
  const std::string domain = std::to_string(kDomainSecureRevoked + p.index);
  Process refused({BinDir() + "/riderless-controller", "--domain", domain, "--security", dir});
  EXPECT_EQ(refused.Wait(30s), 2) << refused.Describe();
  EXPECT_NE(refused.Stderr().find("revoked (serial"), std::string::npos) << refused.Describe();

  Process revoked({BinDir() + "/riderless-controller", "--middleware", p.second, "--domain",
                   domain, "--security", lost, "--json", "--gains", Gains()});
  Process standby({BinDir() + "/riderless-controller", "--middleware", p.second, "--domain",
                   domain, "--security", dir, "--identity", "standby", "--standby", "--json",
                   "--gains", Gains()});
  Process plant({BinDir() + "/riderless-plant", "--middleware", p.first, "--domain", domain,
                 "--security", dir, "--scenario", "paper-controlled", "--mode", "lockstep",
                 "--json", "--wait-for-controller", "30"});
  ASSERT_EQ(plant.Wait(90s), 0) << plant.Describe() << standby.Describe() << revoked.Describe();
  EXPECT_EQ(standby.Stop(SIGINT, 5s), 0) << standby.Describe();
  EXPECT_EQ(revoked.Stop(SIGINT, 5s), 0) << revoked.Describe();
  const auto j = LastJson(plant);
  EXPECT_FALSE(j["fallen"].get<bool>()) << j.dump(2);
  EXPECT_EQ(j["missing_commands"], 0) << j.dump(2);
  EXPECT_EQ(j["commander"]["strength"], 50) << "the standby's: " << j.dump(2);
  EXPECT_EQ(LastJson(revoked)["states"], 0) << revoked.Describe();
  fs::remove_all(base);
}

INSTANTIATE_TEST_SUITE_P(Pairings, SecureRevocation, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "plant_", "controllers_");
});

// docs/security.md's one-machine run: every service with its own identity, Cyclone DDS plant and
// Fast DDS controller.
TEST(SecureRun, RiderlessRunWithSecurityKeepsTheBicycleUpright) {
  Process p({BinDir() + "/riderless", "run", "--security", Deployment::Dir(), "--mode", "lockstep",
             "--plant-middleware", "cyclonedds", "--controller-middleware", "fastdds", "--domain",
             std::to_string(kDomainSecureRun), "--json"});
  ASSERT_EQ(p.Wait(90s), 0) << p.Describe();
  const auto j = LastJson(p);
  EXPECT_FALSE(j["plant"]["fallen"].get<bool>()) << j.dump();
  EXPECT_EQ(j["plant"]["missing_commands"], 0) << j.dump();
}

// docs/security.md's cost measurement: riderless-bench with --security (its ping and spawned pong
// both the bench identity), across vendors.
TEST(SecureBench, PingPongAcrossVendorsWithTheBenchIdentity) {
  Process p({BinDir() + "/riderless-bench", "--domain", std::to_string(kDomainSecureBench),
             "--pairing", "fastdds:cyclonedds", "--cycles", "200", "--period-ms", "2",
             "--no-baselines", "--no-stall-witness", "--quiet", "--json", "--security",
             Deployment::Dir()});
  ASSERT_EQ(p.Wait(90s), 0) << p.Describe();
  const auto j = LastJson(p);
  EXPECT_EQ(j["cycles"], 200) << j.dump();
  EXPECT_TRUE(j["latency_us"]["p50"].is_number()) << j.dump();
}

// Issue 27: the price of security in one run. --compare-plain runs each pairing plain just
// before it runs it secure, and says the ratio.
TEST(SecureBench, ComparePlainGivesTheRatiosOfEachPairing) {
  Process p({BinDir() + "/riderless-bench", "--domain",
             std::to_string(kDomainSecureComparePlain), "--pairing", "cyclonedds:fastdds",
             "--cycles", "200", "--period-ms", "2", "--no-baselines", "--no-stall-witness",
             "--quiet", "--json", "--compare-plain"},
            {{"RIDERLESS_SECURITY", Deployment::Dir()}});
  ASSERT_EQ(p.Wait(90s), 0) << p.Describe();
  const auto j = LastJson(p);
  ASSERT_EQ(j["runs"].size(), 1u) << j.dump();
  const auto& run = j["runs"][0];
  EXPECT_GT(run["plain_latency_us"]["p50"].get<double>(), 0) << run.dump();
  // Secure is not cheaper than plain, nor ten times dearer on any machine this runs on.
  EXPECT_GT(run["security_ratio_p50"].get<double>(), 0.9) << run.dump();
  EXPECT_LT(run["security_ratio_p50"].get<double>(), 10) << run.dump();
  EXPECT_TRUE(run["security_ratio_p99"].is_number()) << run.dump();
  Process refused({BinDir() + "/riderless-bench", "--compare-plain", "--cycles", "10"});
  EXPECT_EQ(refused.Wait(30s), 2) << refused.Describe();
}

}  // namespace
}  // namespace riderless::testing
