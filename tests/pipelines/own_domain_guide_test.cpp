// docs/own-domain.md's commands, run as a reader would run them (issue 31: the guide's `[[step]]`
// did not parse and nothing checked its commands): every ```sh block of the page, in order, in
// one bash with `set -e`, from a scratch folder that looks like the repository's top folder
// (datasets/ and pipelines/ linked, build/explica the binary under test).  A block that fails
// fails the test with the output so far.  Release only: the guide trains several models.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

// As the end-to-end tests tell a sanitized build (tests/run sets it).
bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// The ```sh blocks of a markdown page, in order.
std::vector<std::string> shell_blocks(const std::string& page) {
  std::vector<std::string> blocks;
  std::istringstream in(page);
  std::string line, block;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line == "```sh") {
      inside = true;
      block.clear();
    } else if (inside && line == "```") {
      inside = false;
      blocks.push_back(block);
    } else if (inside) {
      block += line + "\n";
    }
  }
  return blocks;
}

TEST(OwnDomainGuide, EveryCommandOfTheGuideRuns) {
  if (sanitized()) GTEST_SKIP() << "Release only (the guide trains several models)";
  const std::string source = EXPLICA_SOURCE_DIR;
  const auto blocks = shell_blocks(test::slurp(source + "/docs/own-domain.md"));
  ASSERT_GE(blocks.size(), 8u);
  test::ScratchDirectory scratch("explica-own-guide");
  const fs::path d = scratch.path();
  fs::create_directory_symlink(source + "/datasets", d / "datasets");
  fs::create_directory_symlink(source + "/pipelines", d / "pipelines");
  fs::create_directories(d / "build");
  fs::create_symlink(EXPLICA_BINARY, d / "build" / "explica");
  std::string script = "set -eu\ncd '" + d.string() + "'\n";
  for (std::size_t i = 0; i < blocks.size(); ++i)
    script += "echo '=== guide block " + std::to_string(i + 1) + "' >&2\n" + blocks[i];
  std::ofstream(d / "guide.sh") << script;
  const auto r = test::run_shell("bash '" + (d / "guide.sh").string() + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(r.output.size() > 20000 ? r.output.size() - 20000 : 0);
  // What the page says the commands print.
  EXPECT_NE(r.output.find(" here**"), std::string::npos) << "the verdicts of the report (holds / does not hold here)";
  EXPECT_NE(r.output.find("[permute] objects renamed within roles inferred from argument positions"), std::string::npos);
  EXPECT_NE(r.output.find("the model was trained on domain 'logistics', this is domain 'gripper-strips'"), std::string::npos);
  EXPECT_NE(r.output.find("settings of the last run"), std::string::npos);
  EXPECT_NE(r.output.find("valid: "), std::string::npos);
}

}  // namespace
}  // namespace explica
