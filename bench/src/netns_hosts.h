#pragma once

/// @file
/// Hosts for riderless-bench-fleet --hosts H (issue 28): H network namespaces, each with its
/// own loopback and one address on a bridge that a further namespace holds (the switch), one
/// veth from each host to it. What runs in them reaches only the other hosts, never this
/// machine's real network. Needs root and `ip` (iproute2). Private to bench/.

#include <string>
#include <vector>

namespace riderless::bench {

class NetnsHosts {
 public:
  /// Creates `count` hosts (1..8) named after `tag` and this process; host k (0-based) has
  /// 10.79.0.(k+1)/24, only ever inside these namespaces. First deletes the namespaces of an
  /// earlier run with this tag whose process is gone (killed before its destructor ran).
  /// Throws std::runtime_error naming the command that failed (not root, no iproute2).
  NetnsHosts(const std::string& tag, int count);
  ~NetnsHosts();  ///< deletes the namespaces, and with them the veths and the bridge
  NetnsHosts(const NetnsHosts&) = delete;
  NetnsHosts& operator=(const NetnsHosts&) = delete;

  int count() const { return static_cast<int>(hosts_.size()); }
  /// Host k's address on the bridge.
  std::string Address(int k) const;
  /// Every host's address, comma-separated (a process's --peers).
  std::string Addresses() const;
  /// `argv` run inside host k (`ip netns exec` execs it: the pid is the program's own).
  std::vector<std::string> In(int k, std::vector<std::string> argv) const;

  /// Bytes and packets the switch has sent out of its ports so far: every packet between two
  /// hosts once (a unicast packet leaves the bridge by one port).
  struct Traffic {
    double bytes = 0, packets = 0;
  };
  Traffic Switched() const;

 private:
  void Delete();
  static void SweepDead(const std::string& tag);

  std::vector<std::string> hosts_;
  std::string switch_, dev_;
};

}  // namespace riderless::bench
