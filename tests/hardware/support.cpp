#include "support.hpp"

#include <spawn.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "mmca/hardware/drivers.hpp"
#include "mmca/hardware/keys.hpp"

extern char** environ;

namespace mmca::hardware::test {

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::path(MMCA_BINARY_DIR) / "hardware_tests_out" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

namespace {
void put(const std::filesystem::path& p, const std::string& text, bool secret) {
  std::ofstream(p) << text << "\n";
  ::chmod(p.c_str(), secret ? 0600 : 0644);
}
}  // namespace

void write_keys(const std::filesystem::path& dir) {
  const KeyPair s = generate_keypair(), c = generate_keypair();
  put(dir / "server.key", s.public_z85, false);
  put(dir / "server.key_secret", s.secret_z85, true);
  put(dir / "client.key", c.public_z85, false);
  put(dir / "client.key_secret", c.secret_z85, true);
  put(dir / "authorized_clients", c.public_z85, false);
}

std::unique_ptr<runtime::Driver> sim_driver(const runtime::InterfaceOptions& options) {
  runtime::DriverRegistry registry;
  register_builtin_drivers(registry);
  auto d = registry.create("sim");
  d->configure(options);
  return d;
}

int spawn_shell(const std::string& cmd) {
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
    return -1;
  return pid;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string wait_for_endpoint(const std::filesystem::path& err_file) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    std::istringstream in(slurp(err_file));
    std::string word;
    while (in >> word)
      if (word.rfind("tcp://", 0) == 0) return word;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return "";
}

ServerThread::ServerThread(std::unique_ptr<runtime::Driver> driver, ServerOptions options) {
  options.listen = "tcp://127.0.0.1:*";
  server_ = std::make_unique<Server>(std::move(driver), std::move(options));
  thread_ = std::thread([this] { server_->serve(stop_); });
}

void ServerThread::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

ServerThread::~ServerThread() {
  stop();
}

}  // namespace mmca::hardware::test
