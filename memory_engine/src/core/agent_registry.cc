#include "ella/engine/core/agent_registry.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/agent_state.h"
#include "core/key_codec.h"
#include "core/rocks_storage.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

constexpr char kNextAgentIdKey[] = "next_agent_internal_id";
/// Keeps AgentPrefixEnd(id) = id + 1 representable.
constexpr uint32_t kMaxInternalId = UINT32_MAX - 1;

}  // namespace

absl::Status AgentNotFound(absl::string_view agent_id) {
  return absl::NotFoundError(absl::StrCat("agent \"", agent_id, "\" not found"));
}

absl::Status ImportedAgentExists(absl::string_view agent_id) {
  return absl::AlreadyExistsError(absl::StrCat(
      "agent \"", agent_id,
      "\" already exists; import with replace (ellactl admin import --replace) to overwrite it, "
      "or delete it first"));
}

absl::Status CheckByteQuota(const AgentState& agent, uint64_t max_bytes_per_agent, int64_t delta,
                            absl::string_view field) {
  const uint64_t stored = agent.quota_bytes();
  if (max_bytes_per_agent == 0 || delta <= 0 ||
      stored + static_cast<uint64_t>(delta) <= max_bytes_per_agent) {
    return absl::OkStatus();
  }
  return absl::ResourceExhaustedError(absl::StrCat(
      field, ": agent \"", agent.record.agent_id(), "\" stores ", stored, " bytes; ", delta,
      " more would exceed its quota of ", max_bytes_per_agent,
      " bytes (--max-bytes-per-agent); delete events, knowledge or spatial memory first"));
}

AgentInfo ToAgentInfo(const ella::memory::storage::AgentRecord& record) {
  AgentInfo info;
  info.agent_id = record.agent_id();
  info.display_name = record.display_name();
  info.profile.insert(record.profile().begin(), record.profile().end());
  info.embedding = EmbeddingSpec{record.text_model(), record.text_dim(), record.image_model(),
                                 record.image_dim()};
  info.created_at = record.created_at_us();
  info.event_count = record.event_count();
  return info;
}

AgentInfo InfoOf(const AgentState& agent) {
  AgentInfo info = ToAgentInfo(agent.record);
  info.episodic_bytes = agent.stored_bytes;
  info.semantic_bytes = agent.semantic_bytes;
  info.spatial_bytes = agent.spatial_bytes;
  return info;
}

AgentRegistry::AgentRegistry(RocksStorage* storage, const EngineLimits* limits,
                             FamilyFactories families)
    : storage_(storage), limits_(limits), families_(std::move(families)) {}

AgentRegistry::~AgentRegistry() = default;

std::shared_ptr<AgentState> AgentRegistry::NewState(uint32_t internal_id,
                                                    const EmbeddingSpec& embedding) const {
  auto state = std::make_shared<AgentState>();
  state->internal_id = internal_id;
  state->embedding = embedding;
  state->episodic = families_.episodic(embedding);
  state->semantic = families_.semantic(embedding);
  state->spatial = families_.spatial(embedding);
  return state;
}

absl::Status AgentRegistry::Load() {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(std::optional<std::string> next, storage_->Get(Family::kMeta, kNextAgentIdKey));
  if (next.has_value()) {
    if (next->size() != 4) return absl::DataLossError("malformed agent id counter");
    next_internal_id_ = keys::ReadBigEndian32(*next);
  }
  std::unique_ptr<rocksdb::Iterator> it =
      storage_->NewIterator(Family::kAgents, rocksdb::ReadOptions());
  for (it->SeekToFirst(); it->Valid(); it->Next()) {
    ella::memory::storage::AgentRecord record;
    if (!record.ParseFromArray(it->value().data(), static_cast<int>(it->value().size()))) {
      return absl::DataLossError(absl::StrCat("malformed record of agent ", it->key().ToString()));
    }
    if (record.internal_id() >= next_internal_id_) {
      return absl::DataLossError("agent internal id beyond the allocation counter");
    }
    std::shared_ptr<AgentState> state =
        NewState(record.internal_id(), ToAgentInfo(record).embedding);
    const std::string agent_id = record.agent_id();
    {
      absl::MutexLock agent_lock(&state->mu);
      state->record = std::move(record);
    }
    agents_.emplace(agent_id, std::move(state));
  }
  RETURN_IF_ERROR(FromRocks(it->status(), "loading agents"));
  return DiscardInterruptedImports();
}

absl::StatusOr<AgentInfo> AgentRegistry::Create(const AgentSpec& spec, TimeMicros now) {
  RETURN_IF_ERROR(ValidateAgentId(spec.agent_id, *limits_));
  RETURN_IF_ERROR(ValidateString(spec.display_name, limits_->max_text_bytes, "display_name"));
  RETURN_IF_ERROR(ValidateStringMap(spec.profile, *limits_, "profile"));
  ASSIGN_OR_RETURN(EmbeddingSpec embedding, ResolveEmbeddingSpec(spec.embedding, *limits_));

  absl::MutexLock lock(&mu_);
  if (agents_.contains(spec.agent_id)) {
    return absl::AlreadyExistsError(absl::StrCat("agent \"", spec.agent_id, "\" already exists"));
  }
  if (next_internal_id_ > kMaxInternalId) {
    return absl::ResourceExhaustedError("agent internal ids exhausted");
  }
  std::shared_ptr<AgentState> state = NewState(next_internal_id_, embedding);
  absl::MutexLock agent_lock(&state->mu);
  ella::memory::storage::AgentRecord& r = state->record;
  r.set_internal_id(state->internal_id);
  r.set_agent_id(spec.agent_id);
  r.set_display_name(spec.display_name);
  r.mutable_profile()->insert(spec.profile.begin(), spec.profile.end());
  r.set_text_model(embedding.text_model);
  r.set_text_dim(embedding.text_dim);
  r.set_image_model(embedding.image_model);
  r.set_image_dim(embedding.image_dim);
  r.set_created_at_us(now);
  r.set_next_event_id(1);  // 0 means "no event"

  std::string counter;
  keys::AppendBigEndian32(next_internal_id_ + 1, counter);
  rocksdb::WriteBatch batch;
  batch.Put(storage_->handle(Family::kMeta), kNextAgentIdKey, counter);
  batch.Put(storage_->handle(Family::kAgents), spec.agent_id, r.SerializeAsString());
  RETURN_IF_ERROR(storage_->Write(batch));
  ++next_internal_id_;
  AgentInfo info = ToAgentInfo(r);
  agents_.emplace(spec.agent_id, std::move(state));
  return info;
}

absl::StatusOr<std::shared_ptr<AgentState>> AgentRegistry::Find(absl::string_view agent_id) const {
  RETURN_IF_ERROR(ValidateAgentId(agent_id, *limits_));
  absl::ReaderMutexLock lock(&mu_);
  auto it = agents_.find(agent_id);
  if (it == agents_.end()) return AgentNotFound(agent_id);
  return it->second;
}

absl::StatusOr<AgentInfo> AgentRegistry::Get(absl::string_view agent_id) const {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> state, Find(agent_id));
  absl::MutexLock agent_lock(&state->mu);
  if (state->deleted) return AgentNotFound(agent_id);
  return InfoOf(*state);
}

std::vector<std::shared_ptr<AgentState>> AgentRegistry::States() const {
  std::vector<std::shared_ptr<AgentState>> states;
  absl::ReaderMutexLock lock(&mu_);
  for (const auto& [id, state] : agents_) states.push_back(state);
  return states;
}

std::vector<AgentInfo> AgentRegistry::List() const {
  const std::vector<std::shared_ptr<AgentState>> states = States();
  std::vector<AgentInfo> infos;
  infos.reserve(states.size());
  for (const auto& state : states) {
    absl::MutexLock agent_lock(&state->mu);
    if (!state->deleted) infos.push_back(InfoOf(*state));
  }
  return infos;
}

void AgentRegistry::DeleteRecords(uint32_t internal_id, rocksdb::WriteBatch& batch) const {
  const std::string begin = keys::AgentPrefix(internal_id);
  const std::string end = keys::AgentPrefixEnd(internal_id);
  for (Family family : kAgentFamilies) batch.DeleteRange(storage_->handle(family), begin, end);
}

absl::Status AgentRegistry::Delete(absl::string_view agent_id) {
  RETURN_IF_ERROR(ValidateAgentId(agent_id, *limits_));
  absl::MutexLock lock(&mu_);
  auto it = agents_.find(agent_id);
  if (it == agents_.end()) return AgentNotFound(agent_id);
  // Keeps the state alive until its locks below are released: erasing it from the map may drop
  // the last reference.
  const std::shared_ptr<AgentState> keep = it->second;
  AgentState& state = *keep;
  absl::MutexLock agent_lock(&state.mu);

  rocksdb::WriteBatch batch;
  batch.Delete(storage_->handle(Family::kAgents), std::string(agent_id));
  DeleteRecords(state.internal_id, batch);
  // Waits for running queries. Episodic searches need no mark: their access-time updates check
  // `deleted` under the agent's mutex.
  absl::WriterMutexLock semantic_lock(&state.semantic->mutex());
  absl::WriterMutexLock spatial_lock(&state.spatial->mutex());
  RETURN_IF_ERROR(storage_->Write(batch));
  state.semantic->MarkDropped();
  state.spatial->MarkDropped();
  state.deleted = true;
  agents_.erase(it);
  return absl::OkStatus();
}

bool AgentRegistry::Contains(absl::string_view agent_id) const {
  absl::ReaderMutexLock lock(&mu_);
  return agents_.contains(agent_id);
}

absl::StatusOr<std::shared_ptr<AgentState>> AgentRegistry::ReserveForImport(
    ella::memory::storage::AgentRecord record) {
  RETURN_IF_ERROR(ValidateAgentId(record.agent_id(), *limits_));
  ASSIGN_OR_RETURN(EmbeddingSpec embedding,
                   ResolveEmbeddingSpec(ToAgentInfo(record).embedding, *limits_));
  absl::MutexLock lock(&mu_);
  if (next_internal_id_ > kMaxInternalId) {
    return absl::ResourceExhaustedError("agent internal ids exhausted");
  }
  std::string counter;
  keys::AppendBigEndian32(next_internal_id_ + 1, counter);
  rocksdb::WriteBatch batch;
  batch.Put(storage_->handle(Family::kMeta), kNextAgentIdKey, counter);
  batch.Put(storage_->handle(Family::kMeta), keys::ImportMarker(next_internal_id_), "");
  RETURN_IF_ERROR(storage_->Write(batch));
  std::shared_ptr<AgentState> state = NewState(next_internal_id_++, embedding);
  absl::MutexLock agent_lock(&state->mu);
  record.set_internal_id(state->internal_id);
  state->record = std::move(record);
  return state;
}

absl::Status AgentRegistry::DiscardImport(const AgentState& state) {
  rocksdb::WriteBatch batch;
  DeleteRecords(state.internal_id, batch);
  batch.Delete(storage_->handle(Family::kMeta), keys::ImportMarker(state.internal_id));
  return storage_->Write(batch);
}

absl::Status AgentRegistry::DiscardInterruptedImports() {
  const std::string begin = keys::kImportMarkerPrefix;
  std::string end = begin;
  end.back() = static_cast<char>(end.back() + 1);
  rocksdb::WriteBatch batch;
  RETURN_IF_ERROR(
      ForEachInRange(*storage_, Family::kMeta, begin, end, "finding interrupted imports",
                     [&](std::string_view id, const rocksdb::Slice&) {
                       if (id.size() != 4) return absl::DataLossError("malformed import marker");
                       DeleteRecords(keys::ReadBigEndian32(id), batch);
                       batch.Delete(storage_->handle(Family::kMeta), begin + std::string(id));
                       return absl::OkStatus();
                     }));
  return batch.Count() == 0 ? absl::OkStatus() : storage_->Write(batch);
}

absl::Status AgentRegistry::Adopt(std::shared_ptr<AgentState> state, bool replace) {
  absl::MutexLock lock(&mu_);
  std::string agent_id, record;
  {
    absl::MutexLock agent_lock(&state->mu);
    agent_id = state->record.agent_id();
    record = state->record.SerializeAsString();
  }
  rocksdb::WriteBatch batch;
  batch.Put(storage_->handle(Family::kAgents), agent_id, record);
  batch.Delete(storage_->handle(Family::kMeta), keys::ImportMarker(state->internal_id));
  auto it = agents_.find(agent_id);
  if (it == agents_.end()) {
    RETURN_IF_ERROR(storage_->Write(batch));
    agents_.emplace(agent_id, std::move(state));
    return absl::OkStatus();
  }
  if (!replace) return ImportedAgentExists(agent_id);
  // The old agent's records go in the same batch that makes the new one visible: a reader sees
  // one or the other, never neither.
  const std::shared_ptr<AgentState> old = it->second;
  absl::MutexLock old_lock(&old->mu);
  DeleteRecords(old->internal_id, batch);
  absl::WriterMutexLock semantic_lock(&old->semantic->mutex());
  absl::WriterMutexLock spatial_lock(&old->spatial->mutex());
  RETURN_IF_ERROR(storage_->Write(batch));
  old->semantic->MarkDropped();
  old->spatial->MarkDropped();
  old->deleted = true;
  it->second = std::move(state);
  return absl::OkStatus();
}

}  // namespace ella::engine
