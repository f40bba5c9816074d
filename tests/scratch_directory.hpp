#pragma once
// A test's own scratch folder: TEMP/PREFIX-PID-TESTNAME, made empty when the test starts and
// removed when it ends, so that parallel ctest processes never share one and no test leaves files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace explica::test {

class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& prefix)
      : path_(std::filesystem::temp_directory_path() /
              (prefix + "-" + std::to_string(::getpid()) + "-" + current_test_name())) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  static std::string current_test_name() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? info->name() : "outside-a-test";
    for (auto& c : name)
      if (c == '/') c = '_';  // parameterised tests are named SUITE/NAME/INDEX
    return name;
  }

  std::filesystem::path path_;
};

}  // namespace explica::test
