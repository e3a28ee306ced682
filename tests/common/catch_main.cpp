// The one translation unit that compiles Catch2's main, with one check before any test runs:
// ctest registers every test case by its name (catch_discover_tests), and a ';' in a name splits
// it as a CMake list, so that entry would match no case and "pass" without running anything.
// Such a name fails the executable (and with it the build's test discovery), naming the case.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <iostream>

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
  int bad = 0;
  for (const Catch::TestCase& tc : Catch::getAllTestCasesSorted(session.config())) {
    if (tc.name.find(';') == std::string::npos) continue;
    std::cerr << tc.lineInfo.file << ":" << tc.lineInfo.line << ": test case name with ';' (ctest"
              << " would split it and run nothing): \"" << tc.name << "\"\n";
    ++bad;
  }
  if (bad > 0) return 3;
  return session.run();
}
