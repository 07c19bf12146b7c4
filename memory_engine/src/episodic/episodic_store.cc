#include "ella/engine/episodic/episodic_store.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/agent_state.h"
#include "core/key_codec.h"
#include "core/record_codec.h"
#include "core/rocks_storage.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/perception/image_descriptor.h"
#include "episodic/approximate_search.h"
#include "episodic/candidate_set.h"
#include "episodic/event_index.h"
#include "episodic/event_reader.h"
#include "episodic/exact_search.h"
#include "index/search_pool.h"

namespace ella::engine {
namespace {

using ella::memory::storage::EventRecord;

absl::Status WithField(const absl::Status& status, absl::string_view field) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(field, ": ", status.message()));
}

bool InRange(TimeMicros t, const TimeRange& range) {
  return (!range.created_after || t >= *range.created_after) &&
         (!range.created_before || t < *range.created_before);
}

template <typename Values>
bool ContainsAny(const std::vector<std::string>& wanted, const Values& values) {
  for (const auto& v : values) {
    if (std::find(wanted.begin(), wanted.end(), v) != wanted.end()) return true;
  }
  return false;
}

bool MatchesFilter(const EventRecord& record, const EventFilter& filter) {
  if (!InRange(record.created_at_us(), filter.created)) return false;
  if (!filter.places.empty() && std::find(filter.places.begin(), filter.places.end(),
                                          record.place()) == filter.places.end()) {
    return false;
  }
  if (!filter.kinds.empty() &&
      std::find(filter.kinds.begin(), filter.kinds.end(), record.kind()) == filter.kinds.end()) {
    return false;
  }
  if (!filter.names.empty() && !ContainsAny(filter.names, record.names())) return false;
  return true;
}

absl::Status CheckImageBytes(absl::string_view image, const EngineLimits& limits,
                             absl::string_view field) {
  if (image.size() > limits.max_image_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat(
        field, ": ", image.size(), " bytes exceeds the limit of ", limits.max_image_bytes));
  }
  return absl::OkStatus();
}

/// Embeds text with the agent's model when no embedding was given. An external model cannot be
/// run here, so its embedding must come with the text.
absl::Status EmbedTextIfMissing(const EmbeddingSpec& spec, absl::string_view text,
                                std::vector<float>& embedding, absl::string_view field) {
  if (!embedding.empty() || text.empty()) return absl::OkStatus();
  if (spec.text_model != kBuiltinTextModel) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": required, the agent's text model \"",
                                                   spec.text_model, "\" is not built in"));
  }
  embedding = HashedTextEmbedder(spec.text_dim).Embed(text);
  return absl::OkStatus();
}

absl::Status EmbedImageIfMissing(const EmbeddingSpec& spec, const EngineLimits& limits,
                                 absl::string_view image, std::vector<float>& embedding,
                                 absl::string_view image_field, absl::string_view embedding_field) {
  if (image.empty()) return absl::OkStatus();
  RETURN_IF_ERROR(CheckImageBytes(image, limits, image_field));
  if (!embedding.empty()) {
    return WithField(perception::CheckImageSize(image, limits.max_image_pixels).status(),
                     image_field);
  }
  if (spec.image_model != perception::kBuiltinImageModel) {
    return absl::InvalidArgumentError(absl::StrCat(embedding_field,
                                                   ": required, the agent's image model \"",
                                                   spec.image_model, "\" is not built in"));
  }
  absl::StatusOr<std::vector<float>> described =
      perception::DescribeImage(image, limits.max_image_pixels);
  if (!described.ok()) return WithField(described.status(), image_field);
  embedding = *std::move(described);
  return absl::OkStatus();
}

absl::Status ValidateParams(const RetrievalParams& p) {
  if (!std::isfinite(p.epsilon_m) || p.epsilon_m <= 0.0) {
    return absl::InvalidArgumentError("epsilon_m: must be a positive finite number");
  }
  if (!std::isfinite(p.recency_decay_per_hour) || p.recency_decay_per_hour <= 0.0) {
    return absl::InvalidArgumentError("recency_decay_per_hour: must be a positive finite number");
  }
  const std::pair<double, const char*> weights[] = {{p.proximity_weight, "weights.proximity"},
                                                    {p.relevance_weight, "weights.relevance"},
                                                    {p.recency_weight, "weights.recency"}};
  for (const auto& [w, field] : weights) {
    if (!std::isfinite(w) || w < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite and >= 0"));
    }
  }
  return absl::OkStatus();
}

/// RESOURCE_EXHAUSTED when adding `events` events of `bytes` bytes would take the agent past its
/// quotas.
absl::Status CheckQuotas(const AgentState& agent, const EngineLimits& limits, uint64_t events,
                         uint64_t bytes) ABSL_EXCLUSIVE_LOCKS_REQUIRED(agent.mu) {
  const uint64_t count = agent.record.event_count();
  if (limits.max_events_per_agent != 0 && count + events > limits.max_events_per_agent) {
    return absl::ResourceExhaustedError(
        absl::StrCat("events: agent \"", agent.record.agent_id(), "\" holds ", count, " events; ",
                     events, " more would exceed its quota of ", limits.max_events_per_agent,
                     " (--max-events-per-agent); delete events first"));
  }
  return CheckByteQuota(agent, limits.max_bytes_per_agent, static_cast<int64_t>(bytes), "events");
}

/// Everything about a query that can be checked before reading any event.
absl::Status ValidateQuery(const RetrievalQuery& query, const EmbeddingSpec& spec,
                           const EngineLimits& limits) {
  if (query.top_k == 0) return absl::InvalidArgumentError("top_k: must be at least 1");
  if (query.top_k > limits.max_top_k) {
    return absl::ResourceExhaustedError(
        absl::StrCat("top_k: ", query.top_k, " exceeds the limit of ", limits.max_top_k));
  }
  RETURN_IF_ERROR(ValidateLocation(query.location, "location"));
  RETURN_IF_ERROR(ValidateParams(query.params));
  RETURN_IF_ERROR(ValidateString(query.text, limits.max_text_bytes, "text"));
  RETURN_IF_ERROR(ValidateEmbedding(query.text_embedding, spec.text_dim, "text_embedding"));
  RETURN_IF_ERROR(ValidateEmbedding(query.image_embedding, spec.image_dim, "image_embedding"));
  const EventFilter& filter = query.filter;
  for (const auto& [list, field] :
       {std::pair{&filter.places, "filter.places"}, std::pair{&filter.kinds, "filter.kinds"},
        std::pair{&filter.names, "filter.names"}}) {
    RETURN_IF_ERROR(ValidateStringList(*list, limits, field));
  }
  RETURN_IF_ERROR(ValidateTimeRange(filter.created, "filter."));
  return absl::OkStatus();
}

}  // namespace

EpisodicStore::EpisodicStore(RocksStorage* storage, const AgentRegistry* registry,
                             const EngineLimits* limits, SearchPool* pool)
    : storage_(storage), registry_(registry), limits_(limits), pool_(pool) {}

EpisodicStore::~EpisodicStore() = default;

std::unique_ptr<FamilyState> EpisodicStore::NewAgentState(const EmbeddingSpec& embedding) {
  return std::make_unique<EventIndex>(embedding.text_dim, embedding.image_dim);
}

absl::StatusOr<std::vector<uint64_t>> EpisodicStore::EventsNamed(
    absl::string_view agent_id, const std::function<bool(const std::string&)>& matches,
    size_t max_events) const {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> agent, registry_->Find(agent_id));
  const EventIndex& index = IndexOf(*agent);
  absl::ReaderMutexLock lock(&index.mutex());
  return index.EventsNaming(matches, max_events);
}

absl::Status EpisodicStore::LoadIndexes() {
  for (const std::shared_ptr<AgentState>& agent : registry_->States()) {
    RETURN_IF_ERROR(LoadIndex(*agent));
  }
  return absl::OkStatus();
}

absl::Status EpisodicStore::LoadIndex(AgentState& agent) {
  EventIndex& index = IndexOf(agent);
  // The writers' lock order: the agent's mutex, then the index's.
  absl::MutexLock agent_lock(&agent.mu);
  absl::WriterMutexLock lock(&index.mutex());
  EventReader reader(storage_, agent.internal_id);
  // Events are read in id order, encoded in parallel a batch at a time, appended in order.
  struct Pending {
    uint64_t event_id = 0;
    EventRecord record;
    TimeMicros last_accessed_at = 0;
    std::vector<float> text, image;
  };
  constexpr size_t kBatch = EventIndex::kChunkEvents;
  std::vector<Pending> batch;
  std::vector<EventIndex::Entry> entries;
  const auto flush = [&] {
    index.mutex().AssertHeld();  // by this function, for the helpers too
    entries.resize(batch.size());
    pool_->ParallelFor(batch.size(), [&](size_t i) {
      index.mutex().AssertHeld();
      Pending& p = batch[i];
      const EventRecord& r = p.record;
      std::optional<Vec3> location;
      if (r.has_location()) location = Vec3{r.x(), r.y(), r.z()};
      entries[i] =
          index.MakeEntry(p.event_id, r.created_at_us(), p.last_accessed_at, location, r.place(),
                          r.kind(), {r.names().begin(), r.names().end()}, p.text, p.image);
      index.AssignClusters(entries[i]);  // safe: this thread pool is all that runs
    });
    for (EventIndex::Entry& e : entries) index.Append(std::move(e));
    batch.clear();
  };
  absl::Status read_status;
  const auto read_vector = [&](uint64_t id, keys::Modality modality, uint32_t dim,
                               std::vector<float>& out) {
    ASSIGN_OR_RETURN(rocksdb::Slice bytes, reader.VectorBytes(id, modality));
    if (bytes.size() != size_t{dim} * sizeof(float)) {
      return absl::DataLossError(absl::StrCat("vector of event ", id, " has ",
                                              bytes.size() / sizeof(float), " values, not ", dim));
    }
    out.resize(dim);
    std::memcpy(out.data(), bytes.data(), bytes.size());
    return absl::OkStatus();
  };
  uint64_t stored_bytes = 0;
  RETURN_IF_ERROR(reader.Scan(0, [&](const EventReader::ScanItem& item) {
    Pending& p = batch.emplace_back();
    p.event_id = item.event_id;
    p.record = *item.record;
    stored_bytes += StoredBytes(p.record, agent.embedding);
    p.last_accessed_at = item.last_accessed_at;
    if (p.record.has_text_embedding()) {
      read_status.Update(
          read_vector(item.event_id, keys::Modality::kText, agent.embedding.text_dim, p.text));
    }
    if (p.record.has_image_embedding()) {
      read_status.Update(
          read_vector(item.event_id, keys::Modality::kImage, agent.embedding.image_dim, p.image));
    }
    if (batch.size() == kBatch) flush();
    return read_status.ok();
  }));
  if (!read_status.ok()) return read_status;
  flush();
  agent.stored_bytes = stored_bytes;
  return absl::OkStatus();
}

absl::Status EpisodicStore::PrepareEvent(const AgentState& agent, Event& event,
                                         absl::string_view field) const {
  const auto sub = [&](absl::string_view name) { return absl::StrCat(field, ".", name); };
  if (event.event_id != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(sub("event_id"), ": assigned by the server; leave it unset"));
  }
  RETURN_IF_ERROR(ValidateLocation(event.location, sub("location")));
  RETURN_IF_ERROR(ValidateString(event.place, limits_->max_short_string_bytes, sub("place")));
  RETURN_IF_ERROR(ValidateString(event.description, limits_->max_text_bytes, sub("description")));
  RETURN_IF_ERROR(ValidateString(event.kind, limits_->max_short_string_bytes, sub("kind")));
  RETURN_IF_ERROR(ValidateStringList(event.names, *limits_, sub("names")));
  RETURN_IF_ERROR(ValidateStringMap(event.attributes, *limits_, sub("attributes")));
  RETURN_IF_ERROR(
      ValidateEmbedding(event.text_embedding, agent.embedding.text_dim, sub("text_embedding")));
  RETURN_IF_ERROR(
      ValidateEmbedding(event.image_embedding, agent.embedding.image_dim, sub("image_embedding")));
  RETURN_IF_ERROR(EmbedTextIfMissing(agent.embedding, event.description, event.text_embedding,
                                     sub("text_embedding")));
  RETURN_IF_ERROR(EmbedImageIfMissing(agent.embedding, *limits_, event.image, event.image_embedding,
                                      sub("image"), sub("image_embedding")));
  event.last_accessed_at = event.created_at;
  return absl::OkStatus();
}

absl::StatusOr<std::vector<uint64_t>> EpisodicStore::AddEvents(absl::string_view agent_id,
                                                               std::vector<Event> events) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  if (events.empty()) return absl::InvalidArgumentError("events: at least one event is required");
  if (events.size() > limits_->max_events_per_batch) {
    return absl::ResourceExhaustedError(absl::StrCat("events: ", events.size(),
                                                     " events exceeds the batch limit of ",
                                                     limits_->max_events_per_batch));
  }
  // Embedding is the slow part: done before taking the agent's write lock.
  for (size_t i = 0; i < events.size(); ++i) {
    RETURN_IF_ERROR(PrepareEvent(agent, events[i], absl::StrCat("events[", i, "]")));
  }

  // So is encoding the index entries; ids are filled in under the lock.
  std::vector<EventIndex::Entry> entries;
  entries.reserve(events.size());
  for (const Event& e : events) {
    entries.push_back(IndexOf(agent).MakeEntry(0, e.created_at, e.last_accessed_at, e.location,
                                               e.place, e.kind, e.names, e.text_embedding,
                                               e.image_embedding));
  }

  absl::MutexLock lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  ella::memory::storage::AgentRecord record = agent.record;
  std::vector<uint64_t> ids;
  ids.reserve(events.size());
  rocksdb::WriteBatch batch;
  std::vector<ella::memory::storage::EventRecord> records;
  records.reserve(events.size());
  uint64_t added_bytes = 0;
  for (const Event& event : events) {
    records.push_back(ToEventRecord(event));
    added_bytes += StoredBytes(records.back(), agent.embedding);
  }
  RETURN_IF_ERROR(CheckQuotas(agent, *limits_, events.size(), added_bytes));
  for (size_t i = 0; i < events.size(); ++i) {
    const Event& event = events[i];
    const uint64_t id = record.next_event_id();
    record.set_next_event_id(id + 1);
    ids.push_back(id);
    const std::string key = keys::EventKey(agent.internal_id, id);
    batch.Put(storage_->handle(Family::kEvents), key, records[i].SerializeAsString());
    batch.Put(storage_->handle(Family::kAccess), key, EncodeTime(event.last_accessed_at));
    if (!event.text_embedding.empty()) {
      batch.Put(storage_->handle(Family::kVectors),
                keys::VectorKey(agent.internal_id, id, keys::Modality::kText),
                EncodeVector(event.text_embedding));
    }
    if (!event.image_embedding.empty()) {
      batch.Put(storage_->handle(Family::kVectors),
                keys::VectorKey(agent.internal_id, id, keys::Modality::kImage),
                EncodeVector(event.image_embedding));
    }
    if (!event.image.empty()) batch.Put(storage_->handle(Family::kBlobs), key, event.image);
  }
  record.set_event_count(record.event_count() + events.size());
  batch.Put(storage_->handle(Family::kAgents), record.agent_id(), record.SerializeAsString());
  absl::WriterMutexLock index_lock(&IndexOf(agent).mutex());
  RETURN_IF_ERROR(storage_->Write(batch));
  for (size_t i = 0; i < entries.size(); ++i) {
    entries[i].event_id = ids[i];
    IndexOf(agent).Append(std::move(entries[i]));
  }
  agent.record = std::move(record);
  agent.stored_bytes += added_bytes;
  return ids;
}

absl::StatusOr<Event> EpisodicStore::GetEvent(absl::string_view agent_id, uint64_t event_id) const {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  if (event_id == 0) return absl::InvalidArgumentError("event_id: must be at least 1");
  EventReader reader(storage_, found->internal_id);
  ASSIGN_OR_RETURN(std::optional<Event> event, reader.Load(event_id));
  if (!event.has_value()) {
    return absl::NotFoundError(
        absl::StrCat("event ", event_id, " of agent \"", agent_id, "\" not found"));
  }
  return *std::move(event);
}

absl::StatusOr<EpisodicStore::ListPage> EpisodicStore::ListEvents(absl::string_view agent_id,
                                                                  const TimeRange& range,
                                                                  uint64_t after_event_id,
                                                                  size_t max_events) const {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  RETURN_IF_ERROR(ValidateTimeRange(range, ""));
  ListPage page;
  if (max_events == 0) return page;
  EventReader reader(storage_, found->internal_id);
  bool more = false;
  absl::Status complete_status;
  RETURN_IF_ERROR(reader.Scan(after_event_id, [&](const EventReader::ScanItem& item) {
    if (!InRange(item.record->created_at_us(), range)) return true;
    if (page.events.size() == max_events) {
      more = true;
      return false;
    }
    absl::StatusOr<Event> event =
        reader.Complete(item.event_id, *item.record, item.last_accessed_at);
    if (!event.ok()) {
      complete_status = event.status();
      return false;
    }
    page.events.push_back(*std::move(event));
    return true;
  }));
  if (!complete_status.ok()) return complete_status;
  if (more) page.resume_after = page.events.back().event_id;
  return page;
}

absl::StatusOr<uint64_t> EpisodicStore::DeleteEvents(absl::string_view agent_id,
                                                     std::span<const uint64_t> event_ids) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;
  if (event_ids.size() > limits_->max_events_per_batch) {
    return absl::ResourceExhaustedError(absl::StrCat("event_ids: ", event_ids.size(),
                                                     " ids exceeds the batch limit of ",
                                                     limits_->max_events_per_batch));
  }
  const std::set<uint64_t> unique(event_ids.begin(), event_ids.end());

  absl::MutexLock lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  rocksdb::WriteBatch batch;
  uint64_t deleted = 0, freed_bytes = 0;
  for (uint64_t id : unique) {
    const std::string key = keys::EventKey(agent.internal_id, id);
    ASSIGN_OR_RETURN(std::optional<std::string> existing, storage_->Get(Family::kEvents, key));
    // All or nothing, like AddEvents: a caller that names a missing event learns it and the
    // batch is not half applied.
    if (!existing.has_value()) {
      const size_t position = static_cast<size_t>(
          std::find(event_ids.begin(), event_ids.end(), id) - event_ids.begin());
      return absl::NotFoundError(absl::StrCat("event_ids[", position, "]: agent ", agent_id,
                                              " has no event ", id, "; nothing was deleted"));
    }
    ++deleted;
    ella::memory::storage::EventRecord removed;
    if (removed.ParseFromString(*existing)) {
      freed_bytes += StoredBytes(removed, agent.embedding);
    }
    for (Family family : {Family::kEvents, Family::kAccess, Family::kBlobs}) {
      batch.Delete(storage_->handle(family), key);
    }
    for (keys::Modality m : {keys::Modality::kText, keys::Modality::kImage}) {
      batch.Delete(storage_->handle(Family::kVectors), keys::VectorKey(agent.internal_id, id, m));
    }
  }
  if (deleted == 0) return uint64_t{0};  // an empty request
  ella::memory::storage::AgentRecord record = agent.record;
  record.set_event_count(record.event_count() - deleted);
  batch.Put(storage_->handle(Family::kAgents), record.agent_id(), record.SerializeAsString());
  absl::WriterMutexLock index_lock(&IndexOf(agent).mutex());
  RETURN_IF_ERROR(storage_->Write(batch));
  for (uint64_t id : unique) IndexOf(agent).Remove(id);
  IndexOf(agent).MaybeCompact();
  agent.record = std::move(record);
  agent.stored_bytes -= std::min(agent.stored_bytes, freed_bytes);
  return deleted;
}

absl::StatusOr<RetrievalResult> EpisodicStore::Retrieve(absl::string_view agent_id,
                                                        const RetrievalQuery& query) {
  const auto start = std::chrono::steady_clock::now();
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  AgentState& agent = *found;

  RETURN_IF_ERROR(ValidateQuery(query, agent.embedding, *limits_));
  std::vector<float> text_embedding = query.text_embedding;
  std::vector<float> image_embedding = query.image_embedding;
  RETURN_IF_ERROR(
      EmbedTextIfMissing(agent.embedding, query.text, text_embedding, "text_embedding"));
  RETURN_IF_ERROR(EmbedImageIfMissing(agent.embedding, *limits_, query.image, image_embedding,
                                      "image", "image_embedding"));

  RetrievalResult result;
  const absl::Status ranked =
      query.mode == RetrievalMode::kReference
          ? RankReference(agent, query, text_embedding, image_embedding, result)
          : RankIndexed(agent, query, text_embedding, image_embedding, result);
  if (!ranked.ok()) return ranked;
  if (!query.read_only) {
    RETURN_IF_ERROR(TouchResults(agent, query.time, result));
  }
  result.elapsed_us = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                                std::chrono::steady_clock::now() - start)
                                                .count());
  return result;
}

namespace {

/// Replaces each ranked event id by the full event from the ranking's snapshot.
absl::Status FillResults(const EventReader& reader, Ranking& ranking, RetrievalResult& result) {
  result.proximity_used = ranking.proximity_used;
  result.relevance_used = ranking.relevance_used;
  result.results.reserve(ranking.top.size());
  for (RankedCandidate& ranked : ranking.top) {
    ASSIGN_OR_RETURN(std::optional<Event> event, reader.Load(ranked.scored.event.event_id));
    if (!event.has_value()) return absl::InternalError("ranked event vanished from snapshot");
    ranked.scored.event = *std::move(event);
    result.results.push_back(std::move(ranked.scored));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status EpisodicStore::RankReference(AgentState& agent, const RetrievalQuery& query,
                                          std::span<const float> text, std::span<const float> image,
                                          RetrievalResult& result) {
  // Step 1: candidates that pass the filter, read from one snapshot.
  EventReader reader(storage_, agent.internal_id);
  const uint64_t event_count = [&] {
    absl::MutexLock lock(&agent.mu);
    return agent.record.event_count();
  }();
  CandidateSet candidates(!text.empty(), agent.embedding.text_dim, !image.empty(),
                          agent.embedding.image_dim, event_count);
  const auto accept = [&](const EventRecord& r) { return MatchesFilter(r, query.filter); };
  RETURN_IF_ERROR(candidates.Load(reader, accept, query.interrupted));

  // Steps 2-5: the reference scorer.
  ScoringQuery scoring{query.time, query.location, text, image, query.top_k, query.params};
  ASSIGN_OR_RETURN(Ranking ranking, ScoreReference(scoring, candidates.View()));
  result.candidates = candidates.size();
  result.rescored = candidates.size();
  return FillResults(reader, ranking, result);
}

absl::Status EpisodicStore::RankIndexed(const AgentState& agent, const RetrievalQuery& query,
                                        std::span<const float> text, std::span<const float> image,
                                        RetrievalResult& result) {
  const EventIndex& index = IndexOf(agent);
  std::optional<EventReader> reader;
  SearchStats stats;
  absl::StatusOr<Ranking> ranking;
  {
    // The snapshot is taken under the index's shared lock: both show the same writes.
    absl::ReaderMutexLock lock(&index.mutex());
    reader.emplace(storage_, agent.internal_id);
    IndexQuery indexed;
    static_cast<ScoringQuery&>(indexed) =
        ScoringQuery{query.time, query.location, text, image, query.top_k, query.params};
    indexed.filter = index.Compile(query.filter);
    indexed.interrupted = query.interrupted;
    const FullVectorReader read = [&](std::span<const VectorRequest> requests,
                                      std::vector<FullVectors>& out) {
      return reader->ReadVectors(requests, out);
    };
    ranking = query.mode == RetrievalMode::kApproximate
                  ? SearchApproximate(index, indexed, read, pool_, &stats)
                  : SearchExact(index, indexed, read, pool_, &stats);
  }
  if (!ranking.ok()) return ranking.status();
  result.candidates = stats.candidates;
  result.rescored = stats.exact;
  return FillResults(*reader, *ranking, result);
}

absl::Status EpisodicStore::TouchResults(AgentState& agent, TimeMicros time,
                                         RetrievalResult& result) {
  if (result.results.empty()) return absl::OkStatus();
  absl::MutexLock lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent.record.agent_id());
  rocksdb::WriteBatch batch;
  const std::string encoded = EncodeTime(time);
  std::vector<ScoredEvent*> touched;
  for (ScoredEvent& scored : result.results) {
    // An event deleted since the snapshot must not get its access record back.
    const std::string key = keys::EventKey(agent.internal_id, scored.event.event_id);
    ASSIGN_OR_RETURN(std::optional<std::string> existing, storage_->Get(Family::kEvents, key));
    if (!existing.has_value()) continue;
    batch.Put(storage_->handle(Family::kAccess), key, encoded);
    touched.push_back(&scored);
  }
  if (touched.empty()) return absl::OkStatus();
  absl::WriterMutexLock index_lock(&IndexOf(agent).mutex());
  RETURN_IF_ERROR(storage_->Write(batch));
  for (ScoredEvent* scored : touched) {
    scored->event.last_accessed_at = time;
    IndexOf(agent).Touch(scored->event.event_id, time);
  }
  return absl::OkStatus();
}

}  // namespace ella::engine
