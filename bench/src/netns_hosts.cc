#include "netns_hosts.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace riderless::bench {
namespace {

void Run(const std::string& cmd) {
  if (std::system((cmd + " >/dev/null 2>&1").c_str()) != 0) {
    throw std::runtime_error("riderless-bench-fleet: network namespace setup failed: " + cmd +
                             " (--hosts needs root and iproute2)");
  }
}

// What `cmd` prints on stdout ("" when it cannot run).
std::string Output(const std::string& cmd) {
  std::FILE* f = ::popen((cmd + " 2>/dev/null").c_str(), "r");
  if (f == nullptr) return "";
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
  ::pclose(f);
  return out;
}

}  // namespace

NetnsHosts::NetnsHosts(const std::string& tag, int count) {
  if (count < 1 || count > 8) throw std::invalid_argument("NetnsHosts: 1..8 hosts");
  SweepDead(tag);
  const std::string base = "rl-" + tag + "-" + std::to_string(::getpid());
  // A veth's name has at most 15 characters.
  const std::string dev = "rlf" + std::to_string(::getpid() % 100000);
  dev_ = dev;
  switch_ = base + "-sw";
  try {
    Run("ip netns add " + switch_);
    Run("ip -n " + switch_ + " link add br0 type bridge");
    Run("ip -n " + switch_ + " link set br0 up");
    for (int k = 0; k < count; ++k) {
      hosts_.push_back(base + "-h" + std::to_string(k + 1));
      const std::string& ns = hosts_.back();
      const std::string h = dev + "h" + std::to_string(k), s = dev + "s" + std::to_string(k);
      Run("ip netns add " + ns);
      Run("ip link add " + h + " netns " + ns + " type veth peer name " + s + " netns " + switch_);
      Run("ip -n " + switch_ + " link set " + s + " master br0");
      Run("ip -n " + switch_ + " link set " + s + " up");
      Run("ip -n " + ns + " link set lo up");
      Run("ip -n " + ns + " addr add " + Address(k) + "/24 dev " + h);
      Run("ip -n " + ns + " link set " + h + " up");
    }
    // A veth end runs only once both ends are up, a moment after the last `set up`, and a
    // bridge without STP forwards at once; DDS vendors skip interfaces not running at start.
    for (int k = 0; k < count; ++k) {
      Run("for i in $(seq 1 300); do ip -n " + hosts_[k] + " link show dev " + dev + "h" +
          std::to_string(k) + " | grep -q 'state UP' && exit 0; sleep 0.01; done; exit 1");
    }
  } catch (...) {
    Delete();
    throw;
  }
}

NetnsHosts::~NetnsHosts() { Delete(); }

void NetnsHosts::Delete() {
  // Deleting a namespace removes its ends of the veths; the switch's takes the bridge.
  for (const auto& ns : hosts_) std::system(("ip netns del " + ns + " 2>/dev/null").c_str());
  if (!switch_.empty()) std::system(("ip netns del " + switch_ + " 2>/dev/null").c_str());
  hosts_.clear();
  switch_.clear();
}

std::string NetnsHosts::Address(int k) const { return "10.79.0." + std::to_string(k + 1); }

std::string NetnsHosts::Addresses() const {
  std::string list;
  for (int k = 0; k < count(); ++k) list += (k ? "," : "") + Address(k);
  return list;
}

std::vector<std::string> NetnsHosts::In(int k, std::vector<std::string> argv) const {
  std::vector<std::string> full = {"/usr/sbin/ip", "netns", "exec", hosts_.at(k)};
  full.insert(full.end(), argv.begin(), argv.end());
  return full;
}

NetnsHosts::Traffic NetnsHosts::Switched() const {
  const std::string out = Output("ip -n " + switch_ + " -s -j link show");
  if (out.empty()) throw std::runtime_error("riderless-bench-fleet: ip -s link printed nothing");
  Traffic t;
  for (const auto& link : nlohmann::json::parse(out)) {
    if (link.value("ifname", "").rfind(dev_ + "s", 0) != 0) continue;
    t.bytes += link["stats64"]["tx"]["bytes"].get<double>();
    t.packets += link["stats64"]["tx"]["packets"].get<double>();
  }
  return t;
}

void NetnsHosts::SweepDead(const std::string& tag) {
  const std::string prefix = "rl-" + tag + "-";
  std::istringstream lines(Output("ip netns list"));
  for (std::string line; std::getline(lines, line);) {
    const std::string name = line.substr(0, line.find(' '));  // "NAME (id: K)"
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size(), name.find('-', prefix.size()) - prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::access(("/proc/" + pid).c_str(), F_OK) != 0) {
      std::system(("ip netns del " + name + " 2>/dev/null").c_str());
    }
  }
}

}  // namespace riderless::bench
