#pragma once

// Translation between the public API messages (ella.memory.v1) and the engine's types. Checks
// that only the wire format can get wrong (timestamps, unset-vs-zero); the engine checks the rest.
#include <google/protobuf/timestamp.pb.h>

#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/types.h"
#include "ella/engine/episodic/retrieval.h"
#include "ella/memory/v1/agent_registry.pb.h"
#include "ella/memory/v1/episodic_memory.pb.h"

namespace ella::server {

namespace v1 = ::ella::memory::v1;

/// Microseconds since the epoch; INVALID_ARGUMENT naming `field` outside 0001-9999 AD.
absl::StatusOr<engine::TimeMicros> FromTimestamp(const google::protobuf::Timestamp& timestamp,
                                                 absl::string_view field);
google::protobuf::Timestamp ToTimestamp(engine::TimeMicros time);
/// A location field: nullopt when not `present`.
std::optional<engine::Vec3> FromProto(bool present, const v1::Vec3& v);
void ToProto(const engine::Vec3& v, v1::Vec3& out);
/// The timestamp when `present`, else nullopt; INVALID_ARGUMENT naming `field` when out of range.
absl::StatusOr<std::optional<engine::TimeMicros>> OptionalTime(
    bool present, const google::protobuf::Timestamp& timestamp, absl::string_view field);

engine::AgentSpec FromProto(const v1::CreateAgentRequest& request);
void ToProto(const engine::AgentInfo& info, v1::Agent& out);

/// A new event as a client writes it (`field` is e.g. "events[3]").
absl::StatusOr<engine::Event> FromProto(const v1::Event& event, absl::string_view field);
void ToProto(const engine::Event& event, v1::Event& out);

absl::StatusOr<engine::TimeRange> FromProto(const v1::ListEventsRequest& request);

absl::StatusOr<engine::RetrievalQuery> FromProto(const v1::RetrieveRequest& request);
void ToProto(const engine::ScoredEvent& scored, v1::ScoredEvent& out);
void ToProto(const engine::RetrievalResult& result, v1::RetrieveResponse& out);

}  // namespace ella::server
