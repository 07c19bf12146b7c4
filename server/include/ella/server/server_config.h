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
};

}  // namespace ella::server
