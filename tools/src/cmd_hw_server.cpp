// mmca hw-server --driver NAME --keys DIR: runs a driver next to the robot and serves it to the
// engine's network backend over ZeroMQ with CURVE (docs/hardware.md). Listens on loopback unless
// --listen names another address. Runs until SIGINT/SIGTERM (or --duration); every session,
// refusal, hold and the final counters go to stderr, the counters also as JSON on stdout with
// --format json.
// Exit status: 0 stopped by a signal or --duration, 1 bad keys, certificate or driver options,
// 2 usage or I/O error (cannot listen, cannot load the driver library).

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>  // sigaction, SIGINT, SIGTERM (POSIX, through glibc's signal.h)
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "mmca/analysis/certificate.hpp"
#include "mmca/hardware/drivers.hpp"
#include "mmca/hardware/server.hpp"
#include "mmca/hardware/stats_json.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct ServerArgs {
  std::string driver = "sim";
  std::vector<std::string> driver_libs;
  std::string listen = "tcp://127.0.0.1:7700";
  std::string keys;
  int watchdog = 20;
  std::vector<std::string> options;
  std::vector<std::string> certificates;
  bool require_certificate = false;
  double duration_s = 0.0;
  std::string format = "text";
};

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

// Serves until SIGINT or SIGTERM, or for duration_s seconds when it is positive.
void serve_until_stopped(hardware::Server& server, double duration_s) {
  g_stop.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::thread timer;
  if (duration_s > 0) {
    timer = std::thread([d = duration_s] {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(d);
      while (!g_stop.load() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      g_stop.store(true);
    });
  }
  server.serve(g_stop);
  if (timer.joinable()) timer.join();
}

// The built-in drivers, then those of --driver-lib; false (said) when a library fails to load.
bool load_drivers(const ServerArgs& args, runtime::DriverRegistry& drivers) {
  hardware::register_builtin_drivers(drivers);
  for (const auto& lib : args.driver_libs) {
    try {
      std::cerr << "hw-server: loaded driver '" << runtime::load_driver_library(lib, drivers)
                << "' from " << lib << "\n";
    } catch (const runtime::DriverError& e) {
      std::cerr << "mmca hw-server: error: " << e.what() << "\n";
      return false;
    }
  }
  return true;
}

int run(const ServerArgs& args) {
  runtime::DriverRegistry& drivers = runtime::global_drivers();
  if (!load_drivers(args, drivers)) return kExitUsage;
  runtime::InterfaceOptions options;
  for (const auto& kv : args.options) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "mmca hw-server: error: --option " << kv << ": expected KEY=VALUE\n";
      return kExitUsage;
    }
    options[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  hardware::ServerOptions so;
  so.listen = args.listen;
  so.watchdog_cycles = args.watchdog;
  so.require_certificate = args.require_certificate;
  std::unique_ptr<runtime::Driver> driver;
  try {
    so.keys = hardware::load_server_keys(args.keys);
    for (const auto& path : args.certificates) {
      const analysis::Certificate c = analysis::read_certificate(path);
      if (c.gate != "passed") throw analysis::CertificateError(path + ": gate not passed");
      so.certificates.push_back(analysis::sha256_from_hex(c.ir_sha256));
    }
    driver = drivers.create(args.driver);
    driver->configure(options);
  } catch (const std::exception& e) {
    std::cerr << "mmca hw-server: error: " << e.what() << "\n";
    return kExitErrors;
  }
  const runtime::DriverInfo info = driver->info();
  std::unique_ptr<hardware::Server> server;
  try {
    server = std::make_unique<hardware::Server>(std::move(driver), so);
  } catch (const std::exception& e) {
    std::cerr << "mmca hw-server: error: " << e.what() << "\n";
    return kExitUsage;
  }
  server->set_log([](const std::string& line) { std::cerr << "hw-server: " << line << "\n"; });
  std::cerr << "hw-server: listening on " << server->endpoint() << " (driver " << info.name
            << ", interface " << info.interface << ", CURVE, " << so.keys.authorised.size()
            << " authorised client key(s), watchdog " << args.watchdog << " cycles"
            << (args.require_certificate ? ", certificate required" : "") << ")" << std::endl;

  serve_until_stopped(*server, args.duration_s);

  const hardware::ServerStats& st = server->stats();
  const nlohmann::json j = hardware::server_stats_json(st, server->endpoint(), info.name);
  std::cerr << "hw-server: stopped: " << hardware::server_stats_summary(st) << "\n";
  if (args.format == "json") std::cout << j.dump(2) << "\n";
  return kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto args = std::make_shared<ServerArgs>();
  app.add_option("--driver", args->driver, "driver to serve (default sim)")->type_name("NAME");
  app.add_option("--driver-lib", args->driver_libs,
                 "load a driver from a shared library (repeatable)")
      ->type_name("PATH.so");
  app.add_option("--listen", args->listen, "ZeroMQ endpoint (default tcp://127.0.0.1:7700)")
      ->type_name("ENDPOINT");
  app.add_option("--keys", args->keys, "key directory (mmca keygen)")->required()->type_name("DIR");
  app.add_option("--watchdog", args->watchdog,
                 "cycles without a valid command before the driver is held (default 20)")
      ->check(in_range({1, 1000000, "cycles", false, true}));
  app.add_option("--option", args->options, "a driver option (repeatable)")->type_name("KEY=VALUE");
  app.add_option("--certificate", args->certificates,
                 "a certificate (mmca verify --certificate) this server accepts (repeatable)")
      ->type_name("FILE");
  app.add_flag("--require-certificate", args->require_certificate,
               "admit only clients presenting the IR hash of an accepted certificate");
  app.add_option("--duration", args->duration_s, "stop after S seconds (default: on a signal)")
      ->check(in_range({0.0, 1e6, "s", true}))
      ->type_name("S");
  app.add_option("--format", args->format, "final counters: text (stderr) or json (stdout too)")
      ->check(CLI::IsMember({"text", "json"}));
  app.footer(
      "Exit status: 0 stopped (signal or --duration), 1 bad keys, certificate or driver "
      "options, 2 usage or I/O error (cannot listen, cannot load a driver library).");
  return [args] { return run(*args); };
}

const bool registered = register_command(
    {"hw-server", "Serve a robot driver to mmca run --backend net over ZeroMQ with CURVE", setup});

}  // namespace
}  // namespace mmca::tools
