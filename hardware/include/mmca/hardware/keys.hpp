// CURVE key pairs (Curve25519, Z85-encoded as libzmq prints them) and the key directory layout
// `mmca keygen DIR` writes and `hw-server --keys DIR` / `run --backend net --keys DIR` read:
//
//   DIR/server.key         the server's public key (40 Z85 characters and a newline)
//   DIR/server.key_secret  the server's secret key (mode 0600)
//   DIR/client.key         the client's public key
//   DIR/client.key_secret  the client's secret key (mode 0600)
//   DIR/authorized_clients public keys of the clients the server admits, one per line
//                          (a line starting with '#' is a comment; so is text after a key)
//
// The server reads server.key, server.key_secret and authorized_clients; the client reads
// client.key, client.key_secret and server.key. On two machines, copy the files accordingly.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mmca::hardware {

class KeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KeyPair {
  std::string public_z85;  // 40 characters
  std::string secret_z85;
};

/// A fresh key pair (libzmq's zmq_curve_keypair over libsodium). Throws KeyError when this
/// libzmq was built without CURVE.
KeyPair generate_keypair();

/// The 32 bytes of a Z85 key; throws KeyError naming `what` when it is not 40 valid characters.
std::array<std::uint8_t, 32> decode_z85_key(const std::string& z85, const std::string& what);

struct ServerKeys {
  KeyPair own;
  std::vector<std::array<std::uint8_t, 32>> authorised;  // client public keys (binary)
};

struct ClientKeys {
  KeyPair own;
  std::string server_public_z85;
};

/// Read the files above; throw KeyError naming the file and what is wrong (missing, malformed,
/// secret key readable by others, a public key that does not belong to the secret one).
ServerKeys load_server_keys(const std::string& dir);
ClientKeys load_client_keys(const std::string& dir);

}  // namespace mmca::hardware
