#pragma once
// The two-node test Slurm cluster of slurm_cluster.sh from C++, shared by the Slurm tests
// (slurm_cluster_test.cpp) and distributed_bench --slurm: starting and stopping it, the network it
// made (DIR/names), and the Cyclone configs of DDS workers run as its tasks with the coordinator
// outside (peers only, over the addresses the script made: the coordinator on the bridge, .1; the
// workers on their node's veth, .2 and .3, the only non-loopback interface in their namespace).
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/pipelines/command_runner.hpp"

namespace explica::test {

inline std::filesystem::path slurm_cluster_script() {
  return std::filesystem::path(EXPLICA_SOURCE_DIR) / "tests" / "pipelines" / "slurm_cluster.sh";
}

// `slurm_cluster.sh start DIR`: exit 0 once both nodes are idle, 77 where this machine cannot run
// it (the output says why), 1 on a failure.
inline CommandResult start_slurm_cluster(const std::filesystem::path& dir) {
  return run_shell(slurm_cluster_script().string() + " start " + dir.string() + " 2>&1");
}

// Stops every daemon and removes every namespace, veth and bridge the start made (safe twice).
inline void stop_slurm_cluster(const std::filesystem::path& dir) {
  run_shell(slurm_cluster_script().string() + " stop " + dir.string() + " >/dev/null 2>&1");
}

// The cluster's subnet, "10.231.N" (empty when DIR/names is missing: not started).
inline std::string slurm_cluster_net(const std::filesystem::path& dir) {
  std::ifstream names(dir / "names");
  std::string line;
  while (std::getline(names, line))
    if (line.rfind("NET=", 0) == 0) return line.substr(4);
  return "";
}

// A shell command against the cluster (SLURM_CONF set), stdout and stderr together.
inline CommandResult slurm_command(const std::filesystem::path& dir, const std::string& command) {
  return run_shell("SLURM_CONF=" + (dir / "slurm.conf").string() + " " + command + " 2>&1");
}

// The Cyclone config of the coordinator (on the bridge) or of the workers (any node), in `folder`.
inline std::filesystem::path write_slurm_dds_config(const std::filesystem::path& folder, const std::string& net,
                                                    bool coordinator) {
  const std::filesystem::path path = folder / (coordinator ? "coordinator.xml" : "workers.xml");
  std::ofstream o(path);
  o << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><General><Interfaces>"
    << (coordinator ? "<NetworkInterface address=\"" + net + ".1\"/>" : "<NetworkInterface autodetermine=\"true\"/>")
    << "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto"
    << "</ParticipantIndex><MaxAutoParticipantIndex>16</MaxAutoParticipantIndex><Peers>";
  for (const char* host : {".1", ".2", ".3"}) o << "<Peer address=\"" << net << host << "\"/>";
  o << "</Peers><LeaseDuration>3 s</LeaseDuration></Discovery><Tracing><Verbosity>warning</Verbosity>"
    << "<OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>\n";
  return path;
}

}  // namespace explica::test
