#pragma once

#include <cstddef>
#include <string>

#include "ella/engine/engine.h"

namespace ella::server {

/// Everything ella-memory-server is configured with; main() fills it from flags.
struct ServerConfig {
  std::string listen = "127.0.0.1:50051";  ///< host:port; port 0 picks a free one
  engine::Engine::Config engine;           ///< data directory, durability, request limits
  size_t max_message_bytes = 64u << 20;    ///< largest gRPC message received or sent

  /// Require a bearer token on every call (health checks and reflection excepted).
  bool auth = false;
  /// Serve a non-loopback address without auth anyway (refused otherwise).
  bool allow_unauthenticated_remote = false;
  /// With auth and no admin token yet: the first admin token's secret is written here (mode
  /// 0600). Empty: <data_dir>/admin-token.
  std::string admin_token_file;
  /// File holding the key that signs tokens (at least 32 bytes; trailing whitespace ignored).
  /// Give every shard of a deployment the same file: a token issued by one then works on all,
  /// and the first admin token of any shard administers every shard. Empty: plain tokens.
  std::string token_signing_key_file;
  /// PEM files: serve TLS when both are set.
  std::string tls_cert_file, tls_key_file;
  /// PEM file of the CAs client certificates must chain to: set, clients must present one.
  std::string tls_client_ca_file;
};

}  // namespace ella::server
