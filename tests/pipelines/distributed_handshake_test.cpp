// The version/schema handshake of distributed runs (issue 16, test c): a worker announcing
// another schema (EXPLICA_DISTRIBUTED_FAKE_SCHEMA, the documented test hook) gets no work — it
// says it refuses the coordinator, the coordinator says it gives it none — while a worker of
// this build runs the whole pipeline.
#include <gtest/gtest.h>

#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

TEST(DistributedHandshake, WorkerOfAnotherSchemaVersionGetsNoWork) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ScratchDirectory dir("explica-distributed-handshake");
  const fs::path pipeline = write_small_pipeline(dir.path(), 16);
  const std::string domain = test_domain(2);
  const std::string uri = loopback_config();
  ChildProcess other({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "stranger"}, dir.path() / "other",
                     {{"CYCLONEDDS_URI", uri}, {"EXPLICA_DISTRIBUTED_FAKE_SCHEMA", "0000000000000000"}});
  ASSERT_TRUE(other.wait_for_stderr("waiting for work", std::chrono::seconds(10))) << other.errors();
  ChildProcess good({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "good", "--threads", "1"},
                    dir.path() / "good", {{"CYCLONEDDS_URI", uri}});
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain", domain, "--shard-size", "2",
                    "--wait", "20", "--out", (dir.path() / "D").string()},
                   dir.path() / "run", {{"CYCLONEDDS_URI", uri}});
  ASSERT_EQ(run.wait(std::chrono::seconds(60)), 0) << run.errors();
  const std::string log = run.errors();
  EXPECT_NE(log.find("worker stranger (host"), std::string::npos) << log;
  EXPECT_NE(log.find("runs another explica or schema version"), std::string::npos) << log;
  EXPECT_NE(log.find("it gets no work"), std::string::npos) << log;
  ASSERT_TRUE(other.wait_for_stderr("refusing work from coordinator", std::chrono::seconds(5))) << other.errors();
  EXPECT_EQ(other.errors().find(" done ("), std::string::npos) << other.errors();  // ran no shard
  EXPECT_NE(good.errors().find("step scores shard"), std::string::npos) << good.errors();
  EXPECT_EQ(content_hashes(dir.path() / "D").size(), 9u);
}

}  // namespace
}  // namespace explica::test
