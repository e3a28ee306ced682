// A private temporary directory for one test case. ctest -j runs the cases of a suite as
// parallel processes, so a test that writes files must never share a path with another: each
// TempDir is a fresh mkdtemp(3) directory (unique across processes), removed with everything in
// it when the test case ends.
#pragma once

#include <cstdlib>  // mkdtemp (POSIX, through glibc's stdlib.h)
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace mmca::test {

class TempDir {
 public:
  /// A new directory `<tmp>/mmca-<tag>-XXXXXX` (tmp: $TMPDIR or /tmp).
  explicit TempDir(const std::string& tag = "test") {
    std::string pattern =
        (std::filesystem::temp_directory_path() / ("mmca-" + tag + "-XXXXXX")).string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` inside the directory.
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace mmca::test
