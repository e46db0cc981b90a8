#pragma once

// Two test hosts on one machine: a pair of network namespaces joined by a veth link, each
// with its own loopback and one address on the link. What runs inside them can only reach
// the other namespace, never the machine's real network. Needs root (CI runs as root).

#include <unistd.h>

#include <cstdlib>
#include <tuple>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

namespace riderless::testing {

class NetnsPair {
 public:
  /// `tag` keeps names unique per test; addresses are 10.77.0.1 (a) and 10.77.0.2 (b), only
  /// ever inside these namespaces.
  explicit NetnsPair(const std::string& tag)
      : a_("rl-" + tag + "-" + std::to_string(::getpid()) + "-a"),
        b_("rl-" + tag + "-" + std::to_string(::getpid()) + "-b") {
    Run("ip netns add " + a_);
    Run("ip netns add " + b_);
    const std::string va = "veth" + std::to_string(::getpid() % 100000) + "a";
    const std::string vb = "veth" + std::to_string(::getpid() % 100000) + "b";
    Run("ip link add " + va + " netns " + a_ + " type veth peer name " + vb + " netns " + b_);
    for (const auto& [ns, dev, addr] : {std::tuple{a_, va, kAddressA}, std::tuple{b_, vb, kAddressB}}) {
      Run("ip -n " + ns + " link set lo up");
      Run("ip -n " + ns + " addr add " + std::string(addr) + "/24 dev " + dev);
      Run("ip -n " + ns + " link set " + dev + " up");
    }
    // A veth end is only running once both ends are up, a moment after the last `set up`;
    // DDS vendors skip interfaces that are not running when they start.
    for (const auto& [ns, dev] : {std::pair{a_, va}, std::pair{b_, vb}}) {
      Run("for i in $(seq 1 200); do ip -n " + ns + " link show dev " + dev +
          " | grep -q 'state UP' && exit 0; sleep 0.01; done; exit 1");
    }
  }
  ~NetnsPair() {
    // Deleting a namespace removes its end of the veth, and so the pair.
    std::system(("ip netns del " + a_ + " 2>/dev/null").c_str());
    std::system(("ip netns del " + b_ + " 2>/dev/null").c_str());
  }
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  /// `argv` run inside namespace a or b.
  std::vector<std::string> InA(std::vector<std::string> argv) const { return In(a_, std::move(argv)); }
  std::vector<std::string> InB(std::vector<std::string> argv) const { return In(b_, std::move(argv)); }

  static constexpr const char* kAddressA = "10.77.0.1";
  static constexpr const char* kAddressB = "10.77.0.2";

  /// Whether this process may create namespaces (root, and `ip` present).
  static bool Available() { return ::geteuid() == 0 && std::system("ip netns list >/dev/null 2>&1") == 0; }

 private:
  static void Run(const std::string& cmd) {
    if (std::system((cmd + " 2>&1").c_str()) != 0) {
      throw std::runtime_error("network namespace setup failed: " + cmd);
    }
  }
  static std::vector<std::string> In(const std::string& ns, std::vector<std::string> argv) {
    std::vector<std::string> full = {"/usr/sbin/ip", "netns", "exec", ns};
    full.insert(full.end(), argv.begin(), argv.end());
    return full;
  }

  std::string a_, b_;
};

}  // namespace riderless::testing
