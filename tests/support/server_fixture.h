#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "ella/client/memory_client.h"
#include "ella/server/memory_server.h"
#include "temp_dir.h"

namespace ella::testing {

/// 2025-05-01T09:00:00Z, the first simulated day's morning in the server tests.
inline constexpr int64_t kDay1Seconds = 1746090000;

/// A real ella-memory-server on an ephemeral loopback port over RocksDB in a temp dir, and a
/// client connected to it. Restart() keeps the data directory.
class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(); }

  /// `listen` "127.0.0.1:0" picks a port; a restart may ask for the previous address.
  void Start(const std::string& listen = "127.0.0.1:0") {
    server::ServerConfig config = config_;
    config.listen = listen;
    config.engine.data_dir = dir_.Sub("data");
    absl::StatusOr<std::unique_ptr<server::MemoryServer>> started =
        server::MemoryServer::Start(config);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    client::ClientConfig client_config;
    client_config.target = server_->address();
    client_ = std::make_unique<client::MemoryClient>(client_config);
    ASSERT_TRUE(client_->WaitForReady(std::chrono::seconds(10)).ok());
  }

  void Restart() {
    client_.reset();
    server_.reset();  // shuts down and closes the engine
    Start();
  }

  TempDir dir_;
  server::ServerConfig config_;
  std::unique_ptr<server::MemoryServer> server_;
  std::unique_ptr<client::MemoryClient> client_;
};

}  // namespace ella::testing
