#include "mmca/hardware/keys.hpp"

#include <sys/stat.h>
#include <zmq.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mmca::hardware {
namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw KeyError(p.string() + ": cannot read (run `mmca keygen DIR` to create keys)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string read_key_file(const fs::path& p) {
  std::string key = trim(read_text(p));
  (void)decode_z85_key(key, p.string());
  return key;
}

std::string read_secret(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    throw KeyError(p.string() + ": secret key is accessible by group or others (chmod 600 it)");
  }
  return read_key_file(p);
}

// The public key must be the one derived from the secret key (a mixed-up copy is caught here,
// not as a silent authentication failure later).
KeyPair read_pair(const fs::path& dir, const std::string& name) {
  KeyPair k;
  k.public_z85 = read_key_file(dir / (name + ".key"));
  k.secret_z85 = read_secret(dir / (name + ".key_secret"));
  char derived[41] = {};
  if (zmq_curve_public(derived, k.secret_z85.c_str()) != 0 || k.public_z85 != derived) {
    throw KeyError((dir / (name + ".key")).string() + ": does not match " + name + ".key_secret");
  }
  return k;
}

}  // namespace

KeyPair generate_keypair() {
  if (!zmq_has("curve")) throw KeyError("this libzmq was built without CURVE support");
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0) {
    throw KeyError(std::string("zmq_curve_keypair failed: ") + zmq_strerror(zmq_errno()));
  }
  return {pub, sec};
}

std::array<std::uint8_t, 32> decode_z85_key(const std::string& z85, const std::string& what) {
  std::array<std::uint8_t, 32> out{};
  if (z85.size() != 40 || zmq_z85_decode(out.data(), z85.c_str()) == nullptr) {
    throw KeyError(what + ": not a CURVE key (expected 40 Z85 characters)");
  }
  return out;
}

ServerKeys load_server_keys(const std::string& dir) {
  ServerKeys k;
  k.own = read_pair(dir, "server");
  const fs::path list = fs::path(dir) / "authorized_clients";
  std::istringstream in(read_text(list));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    // '#' is a Z85 digit: a comment is a line starting with '#' or text after the key.
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string key = t.substr(0, t.find_first_of(" \t"));
    k.authorised.push_back(decode_z85_key(key, list.string() + ":" + std::to_string(n)));
  }
  return k;
}

ClientKeys load_client_keys(const std::string& dir) {
  ClientKeys k;
  k.own = read_pair(dir, "client");
  k.server_public_z85 = read_key_file(fs::path(dir) / "server.key");
  return k;
}

}  // namespace mmca::hardware
