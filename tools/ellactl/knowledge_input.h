#pragma once

#include <google/protobuf/timestamp.pb.h>

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/memory/v1/semantic_memory.pb.h"

namespace ella::tools {

/// Knowledge items from a JSON-lines file, one object per line, in either of two spellings
/// (mixable):
///   the seed format's entries: {"subject": "Bob", "predicate": "likes", "object": "Old Cafe"}
///     or "value" instead of "object" for a literal, plus "text" and "confidence";
///   KnowledgeItem's proto3 JSON: "objectLiteral", "source" (seed, observation, conversation
///     or the enum's names), "sourceEventId", "learnedAt", "validFrom", "validTo" (RFC 3339),
///     "textEmbedding"; snake_case names are accepted too.
/// A line with neither validFrom nor learnedAt is valid from `default_time` (ellactl's --time);
/// without one that is an error. Unknown keys are errors (usually typos). Blank lines and lines
/// starting with '#' are skipped. Errors name the file and line.
absl::StatusOr<std::vector<ella::memory::v1::KnowledgeItem>> KnowledgeFromJsonLines(
    const std::string& path, const std::optional<google::protobuf::Timestamp>& default_time);

}  // namespace ella::tools
