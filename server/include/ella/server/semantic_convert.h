#pragma once

// Translation between ella.memory.v1 semantic memory messages and the engine's types.
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/context.h"
#include "ella/engine/semantic/semantic_types.h"
#include "ella/memory/v1/semantic_memory.pb.h"

namespace ella::server {

namespace v1 = ::ella::memory::v1;

absl::StatusOr<engine::SemanticNode> FromProto(const v1::Node& node, absl::string_view field);
void ToProto(const engine::SemanticNode& node, v1::Node& out);

absl::StatusOr<engine::KnowledgeItem> FromProto(const v1::KnowledgeItem& item,
                                                absl::string_view field);
void ToProto(const engine::KnowledgeItem& item, v1::KnowledgeItem& out);
void ToProto(const engine::ScoredKnowledge& scored, v1::ScoredKnowledge& out);

absl::StatusOr<engine::KnowledgeFilter> FromProto(const v1::KnowledgeFilter& filter);
absl::StatusOr<engine::KnowledgeQuery> FromProto(const v1::QueryKnowledgeRequest& request);
absl::StatusOr<engine::NeighborsQuery> FromProto(const v1::NeighborsRequest& request);
absl::StatusOr<engine::MultiHopQuery> FromProto(const v1::MultiHopRequest& request);
absl::StatusOr<engine::ContextQuery> FromProto(const v1::ContextRequest& request);

}  // namespace ella::server
