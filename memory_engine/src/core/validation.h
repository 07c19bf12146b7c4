#pragma once

// Input checks shared by the engine's stores. Every message names the offending field the way a
// client spelled it ("events[3].text_embedding"), so errors can be acted on.
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/core/types.h"

namespace ella::engine {

absl::Status ValidateAgentId(absl::string_view agent_id, const EngineLimits& limits);
/// Valid UTF-8 of at most max_bytes.
absl::Status ValidateString(absl::string_view value, size_t max_bytes, absl::string_view field);
absl::Status ValidateStringList(const std::vector<std::string>& values, const EngineLimits& limits,
                                absl::string_view field);
absl::Status ValidateStringMap(const std::map<std::string, std::string>& values,
                               const EngineLimits& limits, absl::string_view field);
/// Finite coordinates.
absl::Status ValidateLocation(const std::optional<Vec3>& location, absl::string_view field);
/// Empty, or exactly `dim` finite values not all zero.
absl::Status ValidateEmbedding(std::span<const float> values, uint32_t dim,
                               absl::string_view field);
/// created_after <= created_before; field_prefix is "" or e.g. "filter.".
absl::Status ValidateTimeRange(const TimeRange& range, absl::string_view field_prefix);

/// Fills in the built-in models and default dimensions and checks the result.
absl::StatusOr<EmbeddingSpec> ResolveEmbeddingSpec(const EmbeddingSpec& requested,
                                                   const EngineLimits& limits);

}  // namespace ella::engine
