#include "ella/engine/engine.h"

#include <rocksdb/utilities/checkpoint.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include "absl/strings/str_cat.h"
#include "agent_archive_impl.h"
#include "core/agent_state.h"
#include "core/rocks_storage.h"
#include "core/token_signing.h"
#include "ella/base/status_macros.h"
#include "index/search_pool.h"

namespace ella::engine {

Engine::Engine(const Config& config) : config_(config) {}

Engine::~Engine() {
  tokens_.reset();
  spatial_.reset();
  semantic_.reset();
  episodic_.reset();
  search_pool_.reset();
  agents_.reset();
  storage_.reset();  // flushes and syncs
}

absl::StatusOr<std::unique_ptr<Engine>> Engine::Open(const Config& config) {
  if (!config.token_signing_key.empty() && config.token_signing_key.size() < kMinSigningKeyBytes) {
    return absl::InvalidArgumentError(absl::StrCat(
        "token_signing_key: ", config.token_signing_key.size(), " bytes, shorter than the ",
        kMinSigningKeyBytes, " required; make one with `openssl rand -base64 32`"));
  }
  std::unique_ptr<Engine> engine(new Engine(config));
  RocksStorage::Config storage_config;
  storage_config.path = config.data_dir;
  storage_config.sync_writes = config.sync_writes;
  storage_config.block_cache_bytes = config.block_cache_bytes;
  storage_config.spatial_write_buffer_bytes = config.spatial_write_buffer_bytes;
  ASSIGN_OR_RETURN(std::unique_ptr<RocksStorage> storage, RocksStorage::Open(storage_config));
  engine->storage_ = std::move(storage);
  const SpatialConfig* spatial = &engine->config_.spatial;
  FamilyFactories families{
      .episodic = &EpisodicStore::NewAgentState,
      .semantic = &SemanticStore::NewAgentState,
      .spatial = [spatial](const EmbeddingSpec&) { return SpatialStore::NewAgentState(*spatial); }};
  engine->agents_ = std::make_unique<AgentRegistry>(engine->storage_.get(), &engine->config_.limits,
                                                    std::move(families));
  RETURN_IF_ERROR(engine->agents_->Load());
  engine->tokens_ =
      std::make_unique<AccessTokens>(engine->storage_.get(), config.token_signing_key);
  RETURN_IF_ERROR(engine->tokens_->Load());
  const size_t threads = config.search_threads != 0
                             ? config.search_threads
                             : std::max(1u, std::thread::hardware_concurrency());
  engine->search_pool_ = std::make_unique<SearchPool>(threads);
  engine->episodic_ =
      std::make_unique<EpisodicStore>(engine->storage_.get(), engine->agents_.get(),
                                      &engine->config_.limits, engine->search_pool_.get());
  RETURN_IF_ERROR(engine->episodic_->LoadIndexes());
  engine->semantic_ = std::make_unique<SemanticStore>(
      engine->storage_.get(), engine->agents_.get(), &engine->config_.limits,
      engine->search_pool_.get(), engine->episodic_.get());
  RETURN_IF_ERROR(engine->semantic_->LoadGraphs());
  engine->spatial_ = std::make_unique<SpatialStore>(
      engine->storage_.get(), engine->agents_.get(), &engine->config_.limits,
      &engine->config_.spatial, engine->semantic_.get());
  RETURN_IF_ERROR(engine->spatial_->Load());
  return engine;
}

absl::Status Engine::Flush() { return storage_->FlushAndSync(); }

absl::Status Engine::Compact() { return storage_->CompactAll(); }

absl::StatusOr<uint64_t> Engine::Checkpoint(const std::string& out_dir) {
  namespace fs = std::filesystem;
  if (out_dir.empty()) return absl::InvalidArgumentError("out_dir: must not be empty");
  std::error_code error;
  const fs::path path = fs::absolute(out_dir, error);
  if (error) return absl::InvalidArgumentError(absl::StrCat("out_dir: ", error.message()));
  if (fs::exists(path, error)) {
    return absl::AlreadyExistsError(absl::StrCat("out_dir: ", path.string(), " already exists"));
  }
  if (!fs::is_directory(path.parent_path(), error)) {
    return absl::FailedPreconditionError(
        absl::StrCat("out_dir: parent directory ", path.parent_path().string(), " does not exist"));
  }
  rocksdb::Checkpoint* raw = nullptr;
  RETURN_IF_ERROR(FromRocks(rocksdb::Checkpoint::Create(storage_->db(), &raw), "checkpoint"));
  const std::unique_ptr<rocksdb::Checkpoint> checkpoint(raw);
  // Flushes the memtables first, so the copy needs no WAL replay.
  RETURN_IF_ERROR(FromRocks(checkpoint->CreateCheckpoint(path.string()),
                            absl::StrCat("checkpoint to ", path.string())));
  uint64_t bytes = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(path, error)) {
    std::error_code size_error;
    const uintmax_t size = entry.file_size(size_error);
    if (!size_error) bytes += size;
  }
  return bytes;
}

absl::StatusOr<std::unique_ptr<AgentExport>> Engine::ExportAgent(absl::string_view agent_id) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> state, agents_->Find(agent_id));
  return std::make_unique<AgentExportImpl>(storage_.get(), state->internal_id,
                                           std::string(agent_id));
}

std::unique_ptr<AgentImport> Engine::ImportAgent(const ImportOptions& options) {
  const auto load = [this](AgentState& state) {
    RETURN_IF_ERROR(episodic_->LoadIndex(state));
    RETURN_IF_ERROR(semantic_->LoadGraph(state));
    return spatial_->LoadMap(state);
  };
  return std::make_unique<AgentImportImpl>(agents_.get(), storage_.get(), &config_.limits, options,
                                           load);
}

}  // namespace ella::engine
