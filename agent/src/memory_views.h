#pragma once

// Between the memory server's messages and the backbone's inputs and outputs.
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "ella/agent/backbone.h"
#include "ella/memory/v1/episodic_memory.pb.h"
#include "ella/memory/v1/semantic_memory.pb.h"

namespace ella::agent {

namespace v1 = ::ella::memory::v1;

absl::Time TimeOf(const google::protobuf::Timestamp& t);
google::protobuf::Timestamp TimestampOf(absl::Time t);

/// An episodic event as the backbone reads it.
RecalledEvent RecalledOf(const v1::Event& event);

/// What a Context call returned, as the backbone reads it (best first).
Memories MemoriesOf(const v1::ContextResponse& context);
/// What a Retrieve call returned (events only).
Memories MemoriesOf(const v1::RetrieveResponse& retrieved);

/// The predicates the agent's conversations write, declared once per agent: a gathering has
/// one place and one start at a time, so a later statement of either supersedes the earlier.
v1::DeclarePredicatesRequest ConversationPredicates(const std::string& agent_id);

/// Facts extracted from a conversation as one AddKnowledge call: source conversation, learned
/// and valid from `time`, linked to the summary event they came from; unknown names become
/// nodes.
v1::AddKnowledgeRequest KnowledgeWriteOf(const std::string& agent_id,
                                         const std::vector<ExtractedFact>& facts,
                                         uint64_t source_event_id, absl::Time time);

}  // namespace ella::agent
