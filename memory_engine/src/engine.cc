#include "ella/engine/engine.h"

#include <algorithm>
#include <thread>

#include "rocks_storage.h"

namespace ella::engine {

Engine::Engine(const Config& config) : config_(config) {}

Engine::~Engine() {
  episodic_.reset();
  agents_.reset();
  storage_.reset();  // flushes and syncs
}

absl::StatusOr<std::unique_ptr<Engine>> Engine::Open(const Config& config) {
  std::unique_ptr<Engine> engine(new Engine(config));
  RocksStorage::Config storage_config;
  storage_config.path = config.data_dir;
  storage_config.sync_writes = config.sync_writes;
  storage_config.block_cache_bytes = config.block_cache_bytes;
  absl::StatusOr<std::unique_ptr<RocksStorage>> storage = RocksStorage::Open(storage_config);
  if (!storage.ok()) return storage.status();
  engine->storage_ = *std::move(storage);
  engine->agents_ =
      std::make_unique<AgentRegistry>(engine->storage_.get(), &engine->config_.limits);
  if (absl::Status s = engine->agents_->Load(); !s.ok()) return s;
  const size_t threads = config.search_threads != 0
                             ? config.search_threads
                             : std::max(1u, std::thread::hardware_concurrency());
  engine->episodic_ = std::make_unique<EpisodicStore>(engine->storage_.get(), engine->agents_.get(),
                                                      &engine->config_.limits, threads);
  if (absl::Status s = engine->episodic_->LoadIndexes(); !s.ok()) return s;
  return engine;
}

absl::Status Engine::Flush() { return storage_->FlushAndSync(); }

}  // namespace ella::engine
