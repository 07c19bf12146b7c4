#include "ella/server/proto_convert.h"

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::server {
namespace {

// 0001-01-01T00:00:00Z and 9999-12-31T23:59:59Z, the range google.protobuf.Timestamp allows.
constexpr int64_t kMinTimestampSeconds = -62135596800;
constexpr int64_t kMaxTimestampSeconds = 253402300799;

/// created_after / created_before as a range; `prefix` ("" or "filter.") names the fields.
absl::StatusOr<engine::TimeRange> ToTimeRange(bool has_after,
                                              const google::protobuf::Timestamp& after,
                                              bool has_before,
                                              const google::protobuf::Timestamp& before,
                                              absl::string_view prefix) {
  ASSIGN_OR_RETURN(std::optional<engine::TimeMicros> from,
                   OptionalTime(has_after, after, absl::StrCat(prefix, "created_after")));
  ASSIGN_OR_RETURN(std::optional<engine::TimeMicros> to,
                   OptionalTime(has_before, before, absl::StrCat(prefix, "created_before")));
  return engine::TimeRange{from, to};
}

template <typename Repeated>
std::vector<std::string> ToVector(const Repeated& values) {
  return std::vector<std::string>(values.begin(), values.end());
}

}  // namespace

absl::StatusOr<engine::TimeMicros> FromTimestamp(const google::protobuf::Timestamp& timestamp,
                                                 absl::string_view field) {
  if (timestamp.seconds() < kMinTimestampSeconds || timestamp.seconds() > kMaxTimestampSeconds ||
      timestamp.nanos() < 0 || timestamp.nanos() > 999999999) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": timestamp outside 0001-01-01 .. 9999-12-31 or nanos out of range"));
  }
  return timestamp.seconds() * 1000000 + timestamp.nanos() / 1000;
}

absl::StatusOr<std::optional<engine::TimeMicros>> OptionalTime(
    bool present, const google::protobuf::Timestamp& timestamp, absl::string_view field) {
  if (!present) return std::optional<engine::TimeMicros>();
  ASSIGN_OR_RETURN(engine::TimeMicros time, FromTimestamp(timestamp, field));
  return std::optional<engine::TimeMicros>(time);
}

std::optional<engine::Vec3> FromProto(bool present, const v1::Vec3& v) {
  if (!present) return std::nullopt;
  return engine::Vec3{v.x(), v.y(), v.z()};
}

void ToProto(const engine::Vec3& v, v1::Vec3& out) {
  out.set_x(v.x);
  out.set_y(v.y);
  out.set_z(v.z);
}

google::protobuf::Timestamp ToTimestamp(engine::TimeMicros time) {
  google::protobuf::Timestamp timestamp;
  int64_t seconds = time / 1000000;
  int64_t micros = time % 1000000;
  if (micros < 0) {  // floor division for times before the epoch
    micros += 1000000;
    --seconds;
  }
  timestamp.set_seconds(seconds);
  timestamp.set_nanos(static_cast<int32_t>(micros * 1000));
  return timestamp;
}

engine::AgentSpec FromProto(const v1::CreateAgentRequest& request) {
  engine::AgentSpec spec;
  spec.agent_id = request.agent_id();
  spec.display_name = request.display_name();
  spec.profile.insert(request.profile().begin(), request.profile().end());
  spec.embedding = engine::EmbeddingSpec{request.text_model(), request.text_dim(),
                                         request.image_model(), request.image_dim()};
  return spec;
}

void ToProto(const engine::AgentInfo& info, v1::Agent& out) {
  out.set_agent_id(info.agent_id);
  out.set_display_name(info.display_name);
  out.mutable_profile()->insert(info.profile.begin(), info.profile.end());
  out.set_text_model(info.embedding.text_model);
  out.set_text_dim(info.embedding.text_dim);
  out.set_image_model(info.embedding.image_model);
  out.set_image_dim(info.embedding.image_dim);
  *out.mutable_created_at() = ToTimestamp(info.created_at);
  out.set_event_count(info.event_count);
  out.set_episodic_bytes(info.episodic_bytes);
  out.set_semantic_bytes(info.semantic_bytes);
  out.set_spatial_bytes(info.spatial_bytes);
}

absl::StatusOr<engine::Event> FromProto(const v1::Event& event, absl::string_view field) {
  if (!event.has_created_at()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".created_at: required"));
  }
  if (event.has_last_accessed_at()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".last_accessed_at: set by the server; leave it unset"));
  }
  engine::Event out;
  out.event_id = event.event_id();
  ASSIGN_OR_RETURN(engine::TimeMicros created,
                   FromTimestamp(event.created_at(), absl::StrCat(field, ".created_at")));
  out.created_at = created;
  out.location = FromProto(event.has_location(), event.location());
  out.place = event.place();
  out.description = event.description();
  out.image = event.image();
  out.text_embedding.assign(event.text_embedding().begin(), event.text_embedding().end());
  out.image_embedding.assign(event.image_embedding().begin(), event.image_embedding().end());
  out.kind = event.kind();
  out.names = ToVector(event.names());
  out.attributes.insert(event.attributes().begin(), event.attributes().end());
  return out;
}

void ToProto(const engine::Event& event, v1::Event& out) {
  out.set_event_id(event.event_id);
  *out.mutable_created_at() = ToTimestamp(event.created_at);
  *out.mutable_last_accessed_at() = ToTimestamp(event.last_accessed_at);
  if (event.location) ToProto(*event.location, *out.mutable_location());
  out.set_place(event.place);
  out.set_description(event.description);
  out.set_image(event.image);
  out.mutable_text_embedding()->Add(event.text_embedding.begin(), event.text_embedding.end());
  out.mutable_image_embedding()->Add(event.image_embedding.begin(), event.image_embedding.end());
  out.set_kind(event.kind);
  for (const std::string& name : event.names) out.add_names(name);
  out.mutable_attributes()->insert(event.attributes.begin(), event.attributes.end());
}

absl::StatusOr<engine::TimeRange> FromProto(const v1::ListEventsRequest& request) {
  return ToTimeRange(request.has_created_after(), request.created_after(),
                     request.has_created_before(), request.created_before(), "");
}

absl::StatusOr<engine::RetrievalQuery> FromProto(const v1::RetrieveRequest& request) {
  if (!request.has_time()) return absl::InvalidArgumentError("time: required");
  engine::RetrievalQuery query;
  ASSIGN_OR_RETURN(engine::TimeMicros time, FromTimestamp(request.time(), "time"));
  query.time = time;
  query.location = FromProto(request.has_location(), request.location());
  query.text = request.text();
  query.image = request.image();
  query.text_embedding.assign(request.text_embedding().begin(), request.text_embedding().end());
  query.image_embedding.assign(request.image_embedding().begin(), request.image_embedding().end());
  query.top_k = request.top_k();
  if (!v1::RetrieveMode_IsValid(request.mode())) {
    return absl::InvalidArgumentError(absl::StrCat("mode: unknown value ", request.mode()));
  }
  switch (request.mode()) {
    case v1::RETRIEVE_MODE_APPROXIMATE:
      query.mode = engine::RetrievalMode::kApproximate;
      break;
    case v1::RETRIEVE_MODE_REFERENCE:
      query.mode = engine::RetrievalMode::kReference;
      break;
    default:
      query.mode = engine::RetrievalMode::kExact;
  }

  engine::RetrievalParams& params = query.params;
  const v1::RetrievalWeights& w = request.weights();
  if (w.proximity() != 0.0 || w.relevance() != 0.0 || w.recency() != 0.0) {
    params.proximity_weight = w.proximity();
    params.relevance_weight = w.relevance();
    params.recency_weight = w.recency();
  }
  if (request.epsilon_m() != 0.0) params.epsilon_m = request.epsilon_m();
  if (request.recency_decay_per_hour() != 0.0) {
    params.recency_decay_per_hour = request.recency_decay_per_hour();
  }

  const v1::RetrievalFilter& f = request.filter();
  query.filter.places = ToVector(f.places());
  query.filter.kinds = ToVector(f.kinds());
  query.filter.names = ToVector(f.names());
  ASSIGN_OR_RETURN(engine::TimeRange created,
                   ToTimeRange(f.has_created_after(), f.created_after(), f.has_created_before(),
                               f.created_before(), "filter."));
  query.filter.created = created;
  query.read_only = request.read_only();
  return query;
}

void ToProto(const engine::ScoredEvent& s, v1::ScoredEvent& scored) {
  ToProto(s.event, *scored.mutable_event());
  scored.set_score(s.score);
  scored.set_proximity(s.proximity);
  scored.set_relevance(s.relevance);
  scored.set_recency(s.recency);
  scored.set_proximity_normalized(s.proximity_normalized);
  scored.set_relevance_normalized(s.relevance_normalized);
  scored.set_recency_normalized(s.recency_normalized);
}

void ToProto(const engine::RetrievalResult& result, v1::RetrieveResponse& out) {
  for (const engine::ScoredEvent& s : result.results) ToProto(s, *out.add_results());
  v1::RetrieveStats* stats = out.mutable_stats();
  stats->set_candidates(result.candidates);
  stats->set_elapsed_us(result.elapsed_us);
  stats->set_proximity_used(result.proximity_used);
  stats->set_relevance_used(result.relevance_used);
  stats->set_rescored(result.rescored);
}

}  // namespace ella::server
