// mmca keygen DIR: writes the CURVE key pairs of a hardware server and one client, and the
// server's list of authorised clients (hardware/include/mmca/hardware/keys.hpp has the layout).
// Secret keys are written with mode 0600. Existing keys are kept unless --force.
// Exit status: 0 written, 1 keys exist already (without --force), 2 usage or I/O error.
#include <sys/stat.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "mmca/hardware/keys.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {

struct KeygenArgs {
  std::string dir;
  std::string format = "text";
  bool force = false;
};

int run(const KeygenArgs& args) {
  namespace fs = std::filesystem;
  const fs::path dir(args.dir);
  const char* names[] = {"server.key", "server.key_secret", "client.key", "client.key_secret",
                         "authorized_clients"};
  if (!args.force) {
    for (const char* n : names) {
      if (fs::exists(dir / n)) {
        std::cerr << "mmca keygen: error: " << (dir / n).string()
                  << " exists (keep it, or replace every key with --force)\n";
        return kExitErrors;
      }
    }
  }
  hardware::KeyPair server, client;
  std::vector<std::string> written;
  try {
    server = hardware::generate_keypair();
    client = hardware::generate_keypair();
    fs::create_directories(dir);
    // Secret files: created 0600 (the umask covers the atomic writer's temporary file too).
    const mode_t old = ::umask(0077);
    try {
      write_file_atomically((dir / "server.key_secret").string(), server.secret_z85 + "\n");
      write_file_atomically((dir / "client.key_secret").string(), client.secret_z85 + "\n");
    } catch (...) {
      ::umask(old);
      throw;
    }
    ::umask(old);
    write_file_atomically((dir / "server.key").string(), server.public_z85 + "\n");
    write_file_atomically((dir / "client.key").string(), client.public_z85 + "\n");
    write_file_atomically((dir / "authorized_clients").string(),
                          "# CURVE public keys of the clients this hw-server admits, one per "
                          "line\n" +
                              client.public_z85 + "  # client.key\n");
    for (const char* n : names) written.push_back((dir / n).string());
  } catch (const std::exception& e) {
    std::cerr << "mmca keygen: error: " << e.what() << "\n";
    return kExitUsage;
  }
  if (args.format == "json") {
    std::cout << nlohmann::json{{"command", "keygen"},
                                {"dir", args.dir},
                                {"server_public", server.public_z85},
                                {"client_public", client.public_z85},
                                {"written", written}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "server public key " << server.public_z85 << "\nclient public key "
              << client.public_z85 << "\n";
    for (const auto& w : written) std::cout << "wrote " << w << "\n";
  }
  return kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto args = std::make_shared<KeygenArgs>();
  app.add_option("DIR", args->dir, "directory for the keys (created if missing)")->required();
  app.add_flag("--force", args->force, "replace existing keys");
  app.add_option("--format", args->format, "output: text (default) or json")
      ->check(CLI::IsMember({"text", "json"}));
  app.footer(
      "Writes server.key, server.key_secret, client.key, client.key_secret and "
      "authorized_clients. The server reads the server pair and authorized_clients, the client "
      "its pair and server.key. Exit status: 0 written, 1 keys exist (no --force), 2 I/O error.");
  return [args] { return run(*args); };
}

const bool registered =
    register_command({"keygen", "Write CURVE key pairs for mmca hw-server and its client", setup});

}  // namespace
}  // namespace mmca::tools
