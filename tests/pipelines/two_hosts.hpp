#pragma once
// Two hosts on one machine for the tests of cut links (distributed_two_hosts_test.cpp,
// distributed_signals_test.cpp): two network namespaces joined by a veth pair that the test makes
// and removes itself (root only; only addresses 10.231.N.1/2 on that pair), and a Cyclone config
// for each end with a peer list.  problem() says why it could not be made (not root, no netns).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/pipelines/command_runner.hpp"

namespace explica::test {

// The namespaces and the veth pair; removed (with everything in them) on destruction.
class TwoHosts {
 public:
  TwoHosts() {
    const int n = ::getpid() % 250;
    a_ = "explica-dA-" + std::to_string(::getpid());
    b_ = "explica-dB-" + std::to_string(::getpid());
    veth_a_ = "exdA" + std::to_string(::getpid() % 100000);
    veth_b_ = "exdB" + std::to_string(::getpid() % 100000);
    address_a_ = "10.231." + std::to_string(n) + ".1";
    address_b_ = "10.231." + std::to_string(n) + ".2";
    const auto made = run_shell("ip netns add " + a_ + " 2>&1 && ip netns add " + b_ + " 2>&1");
    if (made.exit_code != 0) {
      problem_ = "ip netns add is not permitted here: " + made.output;
      return;
    }
    const std::string setup =
        "ip link add " + veth_a_ + " netns " + a_ + " type veth peer name " + veth_b_ + " netns " + b_ + " && " +
        in_a("ip addr add " + address_a_ + "/24 dev " + veth_a_) + " && " + in_a("ip link set " + veth_a_ + " up") +
        " && " + in_a("ip link set lo up") + " && " + in_b("ip addr add " + address_b_ + "/24 dev " + veth_b_) +
        " && " + in_b("ip link set " + veth_b_ + " up") + " && " + in_b("ip link set lo up") + " 2>&1";
    const auto done = run_shell(setup);
    if (done.exit_code != 0) problem_ = "cannot set up the veth pair: " + done.output;
  }
  ~TwoHosts() { run_shell("ip netns del " + a_ + " 2>/dev/null; ip netns del " + b_ + " 2>/dev/null"); }

  const std::string& problem() const { return problem_; }
  std::string in_a(const std::string& command) const { return "ip netns exec " + a_ + " " + command; }
  std::string in_b(const std::string& command) const { return "ip netns exec " + b_ + " " + command; }
  std::vector<std::string> prefix_a() const { return {"ip", "netns", "exec", a_}; }
  std::vector<std::string> prefix_b() const { return {"ip", "netns", "exec", b_}; }
  const std::string& veth_b() const { return veth_b_; }

  // A Cyclone config for one end: that address only, no multicast, both ends as peers.
  std::filesystem::path write_config(const std::filesystem::path& dir, bool end_a) const {
    const std::filesystem::path path = dir / (end_a ? "cyclone-a.xml" : "cyclone-b.xml");
    std::ofstream out(path);
    out << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><General><Interfaces>"
        << "<NetworkInterface address=\"" << (end_a ? address_a_ : address_b_) << "\"/></Interfaces>"
        << "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
        << "<MaxAutoParticipantIndex>16</MaxAutoParticipantIndex><Peers><Peer address=\"" << address_a_
        << "\"/><Peer address=\"" << address_b_ << "\"/></Peers><LeaseDuration>3 s</LeaseDuration></Discovery>"
        << "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>\n";
    return path;
  }

 private:
  std::string a_, b_, veth_a_, veth_b_, address_a_, address_b_, problem_;
};

// argv `b` appended to `a`.
inline std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace explica::test
