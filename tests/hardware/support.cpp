#include "support.hpp"

#include <sys/stat.h>

#include <fstream>

#include "mmca/hardware/drivers.hpp"
#include "mmca/hardware/keys.hpp"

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
