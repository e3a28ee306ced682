// Helpers of the hardware suite: a key directory per test, a hardware server on an ephemeral
// loopback port in a thread of the test process.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "mmca/hardware/server.hpp"

// The two driver libraries of test_driver.cpp (mmca_test_paths in CMakeLists.txt).
extern const char* const mmca_test_path_MMCA_TEST_DRIVER_OK;
extern const char* const mmca_test_path_MMCA_TEST_DRIVER_BAD_ABI;
#define MMCA_TEST_DRIVER_OK (mmca_test_path_MMCA_TEST_DRIVER_OK)
#define MMCA_TEST_DRIVER_BAD_ABI (mmca_test_path_MMCA_TEST_DRIVER_BAD_ABI)

namespace mmca::hardware::test {

/// A fresh directory under the build tree for test `name`.
std::filesystem::path scratch(const std::string& name);
/// Writes server and client pairs and authorized_clients (the layout of keys.hpp) into dir.
void write_keys(const std::filesystem::path& dir);

/// The sim driver, configured with `options`.
std::unique_ptr<runtime::Driver> sim_driver(const runtime::InterfaceOptions& options = {});

/// Starts `/bin/sh -c CMD` (CMD should `exec` the program, so that the pid is its); returns the
/// pid.
int spawn_shell(const std::string& cmd);
/// The endpoint `mmca hw-server` printed into `err_file` (waits up to 10 s; empty if none).
std::string wait_for_endpoint(const std::filesystem::path& err_file);
/// The whole file.
std::string slurp(const std::filesystem::path& p);

/// A Server on tcp://127.0.0.1:* serving in its own thread until destroyed.
class ServerThread {
 public:
  ServerThread(std::unique_ptr<runtime::Driver> driver, ServerOptions options);
  ~ServerThread();
  std::string endpoint() const { return server_->endpoint(); }
  const ServerStats& stats() const { return server_->stats(); }
  void stop();

 private:
  std::unique_ptr<Server> server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace mmca::hardware::test
