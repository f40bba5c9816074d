#pragma once
// What the record file tests share: a scratch folder, a file of sample Plan records, and raw
// bytes in and out of a file (to damage it).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "formats/record_file_stream.hpp"
#include "tests/formats/test_records.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica::formats::testing {

namespace fs = std::filesystem;

using explica::test::slurp;

inline void spit(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class RecordFilesFixture : public ::testing::Test {
 protected:
  explicit RecordFilesFixture(const std::string& prefix) : scratch_(prefix), dir_(scratch_.path()) {}

  // `count` sample plans (test::sample_plan(0..count-1)) written to dir_/name.
  fs::path write_plans(const std::string& name, int count, RecordFileWriterOptions options = {}) {
    const fs::path path = dir_ / name;
    RecordFileSink<Plan> sink(path, R"({"stage":"test"})", options);
    for (int i = 0; i < count; ++i) sink.put(test::sample_plan(i));
    sink.close();
    return path;
  }

  test::ScratchDirectory scratch_;
  const fs::path dir_;
};

}  // namespace explica::formats::testing
