// `riderless security init|check|bundle|revoke`: a DDS Security deployment made and inspected. The roles
// and what each may publish and subscribe are decided here, from the one topic table.

#include "subcommand.h"

#include <ctime>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/bus/topics.h"
#include "riderless/security/deployment.h"

namespace riderless::tools {
namespace {

namespace sec = riderless::security;

template <typename T>
std::string Name() {
  return std::string(bus::Topic<T>::kSpec.name);
}

// Least privilege per role: a process can only publish what its job is. The standby
// controller is a controller that also watches the active one's commands; the operator
// pushes gains and may read every topic (riderless topics/echo), but commands nothing; the
// bench's ping-pong plays plant and controller, so its key belongs on test machines only.
std::vector<sec::RoleSpec> Roles() {
  // Controllers read the plant's status for its model and actuator limit (a pushed schedule
  // must fit them).
  const std::string state = Name<bus::State>(), status = Name<bus::PlantStatus>(),
                    command = Name<bus::Command>(), health = Name<bus::Health>(),
                    gains = Name<bus::GainSchedule>(), ack = Name<bus::GainScheduleAck>();
  return {
      // No partitions: the default partition only (a fleet's directory adds them).
      {"plant", {{state, status}, {command}, {}}, 0},
      {"controller", {{command, ack}, {state, status, gains}, {}}, 0},
      {"standby", {{command, ack}, {state, status, gains, command}, {}}, 0},
      {"monitor", {{health}, {state, status, command, health, gains, ack}, {}}, 0},
      {"operator", {{gains}, {ack, state, status, command, health}, {}}, 0},
      {"bench", {{state, command}, {state, command}, {}}, 0},
  };
}

// A fleet's directory (issue 28, `init --bicycles N`): the bicycle's own roles once per bicycle,
// `plant.<i>`, `controller.<i>` and `standby.<i>`, each allowed only its bicycle's partition
// (a stolen plant key cannot command another bicycle); the monitor, the operator and the bench
// once, in the fleet's pattern (they watch, or push to, any bicycle).
std::vector<sec::RoleSpec> FleetRoles(std::uint32_t bicycles) {
  std::vector<sec::RoleSpec> out;
  for (std::uint32_t i = 1; i <= bicycles; ++i) {
    for (sec::RoleSpec r : Roles()) {
      if (r.identity != "plant" && r.identity != "controller" && r.identity != "standby") continue;
      r.identity += "." + std::to_string(i);
      r.grant.partitions = {bus::BicyclePartition(i)};
      r.bicycle_id = i;
      out.push_back(std::move(r));
    }
  }
  for (sec::RoleSpec r : Roles()) {
    if (r.identity != "monitor" && r.identity != "operator" && r.identity != "bench") continue;
    r.grant.partitions = {bus::kFleetPartition};
    out.push_back(std::move(r));
  }
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
  return out.empty() ? "-" : out;
}

std::string Date(std::time_t t) { return sec::UtcTime(t, "%Y-%m-%d %H:%M UTC"); }

struct InitArgs {
  std::string directory;
  std::uint32_t bicycle_id = 1;
  std::uint32_t bicycles = 0;  ///< a fleet's directory, bicycles 1..N (0: one bicycle's)
  int days = 365;
  std::string not_before;
};

int Init(const InitArgs& a) {
  sec::InitOptions o;
  o.directory = a.directory;
  o.bicycle_id = a.bicycle_id;
  o.days = a.days;
  o.roles = a.bicycles > 0 ? FleetRoles(a.bicycles) : Roles();
  if (a.bicycles > 0) o.bicycle_id = 0;  // the monitor's, operator's and bench's: all of them
  if (!a.not_before.empty()) {
    tm parts{};
    if (strptime(a.not_before.c_str(), "%Y-%m-%d", &parts) == nullptr) {
      throw std::invalid_argument("--not-before '" + a.not_before + "': expected YYYY-MM-DD");
    }
    o.not_before = timegm(&parts);
  }
  sec::InitDirectory(o);
  std::cout << "riderless security init: " << a.directory << " for "
            << (a.bicycles > 0 ? "bicycles 1.." + std::to_string(a.bicycles) + ", each in its own partition"
                               : "bicycle " + std::to_string(a.bicycle_id))
            << ", valid " << a.days << " days\n"
            << "  identity_ca.pem permissions_ca.pem governance.p7s   every host\n";
  if (a.bicycles > 0) {
    std::cout << "  plant.<i>/ controller.<i>/ standby.<i>/   the hosts of bicycle i (--identity plant.<i>, "
                 "--bicycle-id i, --partitions bicycle)\n"
              << "  monitor/ operator/ bench/   the hosts that watch every bicycle (--partitions bicycle)\n";
  } else {
    for (const auto& r : o.roles) {
      std::cout << "  " << r.identity << "/   the host that runs the " << r.identity << "\n";
    }
  }
  std::cout << "  ca-keys/   the two CAs' keys: keep them off the hosts\n"
            << "Start every process with --security " << a.directory
            << " (or RIDERLESS_SECURITY); `riderless security check " << a.directory
            << "` shows who may do what.\n";
  return 0;
}

int Check(const std::string& directory, bool json) {
  const auto reports = sec::DescribeDirectory(directory);
  const std::time_t now = std::time(nullptr);
  bool all_ok = !reports.empty();
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : reports) {
    all_ok = all_ok && r.fault.empty();
    out.push_back({{"identity", r.identity},
                   {"vendor", r.vendor},
                   {"subject", r.subject},
                   {"expires", Date(r.not_after)},
                   {"days_left", (r.not_after - now) / 86400},
                   {"publish", r.grant.publish},
                   {"subscribe", r.grant.subscribe},
                   {"partitions", r.grant.partitions},
                   {"ok", r.fault.empty()},
                   {"fault", r.fault}});
  }
  if (json) {
    std::cout << nlohmann::json{{"directory", directory}, {"identities", out}, {"ok", all_ok}}.dump()
              << "\n";
    return all_ok ? 0 : 1;
  }
  for (const auto& r : reports) {
    std::cout << r.identity << " (" << r.vendor << ")  " << (r.fault.empty() ? "OK" : "FAULT")
              << "\n  subject    " << r.subject << "\n  expires    " << Date(r.not_after)
              << " (" << (r.not_after - now) / 86400 << " days)\n  publishes  "
              << Join(r.grant.publish) << "\n  subscribes " << Join(r.grant.subscribe)
              << "\n  partitions " << (r.grant.partitions.empty() ? "the default" : Join(r.grant.partitions))
              << "\n";
    if (!r.fault.empty()) std::cout << "  fault      " << r.fault << "\n";
  }
  if (reports.empty()) std::cout << directory << ": no identities\n";
  return all_ok ? 0 : 1;
}

struct BundleArgs {
  std::string directory;
  std::vector<std::string> identities;
  std::string out;
};

int Bundle(const BundleArgs& a) {
  sec::BundleIdentities(a.directory, a.identities, a.out);
  std::cout << "riderless security bundle: " << a.out << " holds " << Join(a.identities)
            << " (both vendors), the CA certificates and the governance; no CA key, no other "
               "identity. Copy it to the host and start its process with --security "
            << a.out << ".\n";
  return Check(a.out, false);
}

int Revoke(const std::string& directory, const std::string& identity) {
  const auto added = sec::RevokeIdentity(directory, identity);
  std::cout << "riderless security revoke: " << identity << " revoked in " << directory << "/"
            << "identity_crl.pem (" << (added.empty() ? "already" : Join(added) + " added")
            << ").\nCopy that file to every host's bundle (or make the bundles again): each "
               "process reads it at start, refuses to run as "
            << identity << ", and refuses it as a peer.\n";
  return 0;
}

}  // namespace

Subcommand AddSecurity(CLI::App& riderless) {
  auto action = std::make_shared<std::function<int()>>();
  CLI::App* security = riderless.add_subcommand(
      "security", "DDS Security: make a deployment's keys, certificates and permissions; check them");
  security->require_subcommand(1);

  auto init = std::make_shared<InitArgs>();
  CLI::App* i = security->add_subcommand(
      "init", "make two CAs, the governance and an identity per role (plant, controller, "
              "standby, monitor, operator, bench) with its permissions, signed, in DIR");
  i->add_option("DIR", init->directory, "new directory (no secrets in the repository: keep it out)")
      ->required();
  i->add_option("--bicycle-id", init->bicycle_id, "the bicycle these identities serve (in their names)")
      ->capture_default_str();
  i->add_option("--bicycles", init->bicycles,
                "a fleet's directory: identities plant.<i>, controller.<i>, standby.<i> for bicycles "
                "1..N, each allowed only its bicycle's DDS partition, and monitor, operator, bench "
                "for all of them (the services then run with --partitions bicycle)")
      ->check(CLI::Range(1, 60))
      ->excludes("--bicycle-id");
  i->add_option("--days", init->days, "how long certificates and permissions are valid")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  i->add_option("--not-before", init->not_before,
                "YYYY-MM-DD (UTC) they become valid (default: now; a past date with few --days "
                "makes an expired set, for drills)");
  i->callback([init, action] { *action = [init] { return Init(*init); }; });

  auto dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* c = security->add_subcommand(
      "check", "say what each identity in DIR may publish and subscribe, when it expires, and "
               "whether its files pass the start-up checks (exit 1 if one does not)");
  c->add_option("DIR", *dir, "a directory made by `riderless security init`")->required();
  c->add_flag("--json", *json, "one JSON object");
  c->callback([dir, json, action] { *action = [dir, json] { return Check(*dir, *json); }; });

  auto bundle = std::make_shared<BundleArgs>();
  CLI::App* b = security->add_subcommand(
      "bundle", "copy what one host needs into OUT: the CA certificates, the governance and "
                "only the named identities' files (e.g. `bundle DIR controller --out HOSTDIR`)");
  b->add_option("DIR", bundle->directory, "a directory made by `riderless security init`")->required();
  b->add_option("IDENTITY", bundle->identities, "the identities the host runs as (plant, controller, ...)")
      ->required();
  b->add_option("--out", bundle->out, "new directory for the host's files")->required();
  b->callback([bundle, action] { *action = [bundle] { return Bundle(*bundle); }; });

  auto revoke = std::make_shared<std::pair<std::string, std::string>>();
  CLI::App* r = security->add_subcommand(
      "revoke", "take IDENTITY out: its certificates (both vendors) on the identity CA's "
                "revocation list DIR/identity_crl.pem, which every process reads at start");
  r->add_option("DIR", revoke->first, "the directory `riderless security init` made (with ca-keys/)")
      ->required();
  r->add_option("IDENTITY", revoke->second, "the identity to revoke (e.g. controller)")->required();
  r->callback([revoke, action] {
    *action = [revoke] { return Revoke(revoke->first, revoke->second); };
  });
  return {security, [action] { return (*action)(); }};
}

}  // namespace riderless::tools
