#include "core/validation.h"

#include <cmath>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/perception/image_descriptor.h"

namespace ella::engine {
namespace {

/// Strict UTF-8: no overlong forms, no surrogates, nothing above U+10FFFF.
bool IsValidUtf8(absl::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t extra;
    uint32_t cp;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;  // truncated sequence
    for (size_t j = 1; j <= extra; ++j) {
      const auto cc = static_cast<unsigned char>(s[i + j]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    static constexpr uint32_t kMinForLength[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return false;
    }
    i += extra + 1;
  }
  return true;
}

}  // namespace

absl::Status ValidateString(absl::string_view value, size_t max_bytes, absl::string_view field) {
  if (value.size() > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", value.size(), " bytes exceeds the limit of ", max_bytes));
  }
  if (!IsValidUtf8(value)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": not valid UTF-8"));
  }
  return absl::OkStatus();
}

absl::Status ValidateAgentId(absl::string_view agent_id, const EngineLimits& limits) {
  if (agent_id.empty()) return absl::InvalidArgumentError("agent_id: must not be empty");
  RETURN_IF_ERROR(ValidateString(agent_id, limits.max_agent_id_bytes, "agent_id"));
  for (unsigned char c : agent_id) {
    if (c < 0x20 || c == 0x7F) {
      return absl::InvalidArgumentError("agent_id: must not contain control characters");
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateStringList(const std::vector<std::string>& values, const EngineLimits& limits,
                                absl::string_view field) {
  if (values.size() > limits.max_list_entries) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": ", values.size(), " entries exceeds the limit of ", limits.max_list_entries));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    RETURN_IF_ERROR(
        ValidateString(values[i], limits.max_short_string_bytes, absl::StrCat(field, "[", i, "]")));
  }
  return absl::OkStatus();
}

absl::Status ValidateStringMap(const std::map<std::string, std::string>& values,
                               const EngineLimits& limits, absl::string_view field) {
  if (values.size() > limits.max_list_entries) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": ", values.size(), " entries exceeds the limit of ", limits.max_list_entries));
  }
  for (const auto& [key, value] : values) {
    if (key.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": empty key"));
    RETURN_IF_ERROR(
        ValidateString(key, limits.max_short_string_bytes, absl::StrCat(field, " key")));
    RETURN_IF_ERROR(ValidateString(value, limits.max_attribute_value_bytes,
                                   absl::StrCat(field, "[", key, "]")));
  }
  return absl::OkStatus();
}

absl::Status ValidateLocation(const std::optional<Vec3>& location, absl::string_view field) {
  if (!location) return absl::OkStatus();
  if (!std::isfinite(location->x) || !std::isfinite(location->y) || !std::isfinite(location->z)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": coordinates must be finite"));
  }
  return absl::OkStatus();
}

absl::Status ValidateEmbedding(std::span<const float> values, uint32_t dim,
                               absl::string_view field) {
  if (values.empty()) return absl::OkStatus();
  if (values.size() != dim) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": expected ", dim, " values, got ", values.size()));
  }
  bool any_nonzero = false;
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", i, "]: must be finite, got ", values[i]));
    }
    any_nonzero |= values[i] != 0.0f;
  }
  if (!any_nonzero) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": must not be all zeros"));
  }
  return absl::OkStatus();
}

absl::Status ValidateTimeRange(const TimeRange& range, absl::string_view field_prefix) {
  if (range.created_after && range.created_before && *range.created_after > *range.created_before) {
    return absl::InvalidArgumentError(absl::StrCat(field_prefix, "created_after: is later than ",
                                                   field_prefix, "created_before"));
  }
  return absl::OkStatus();
}

absl::StatusOr<EmbeddingSpec> ResolveEmbeddingSpec(const EmbeddingSpec& requested,
                                                   const EngineLimits& limits) {
  EmbeddingSpec spec = requested;
  if (spec.text_model.empty()) spec.text_model = kBuiltinTextModel;
  if (spec.image_model.empty()) spec.image_model = perception::kBuiltinImageModel;
  RETURN_IF_ERROR(ValidateString(spec.text_model, limits.max_short_string_bytes, "text_model"));
  RETURN_IF_ERROR(ValidateString(spec.image_model, limits.max_short_string_bytes, "image_model"));

  const bool builtin_text = spec.text_model == kBuiltinTextModel;
  if (spec.text_dim == 0) {
    if (!builtin_text) {
      return absl::InvalidArgumentError(
          absl::StrCat("text_dim: required for the external text model \"", spec.text_model, "\""));
    }
    spec.text_dim = kDefaultTextDim;
  }
  const uint32_t min_text_dim = builtin_text ? kMinBuiltinTextDim : 1;
  if (spec.text_dim < min_text_dim || spec.text_dim > limits.max_embedding_dim) {
    return absl::InvalidArgumentError(absl::StrCat("text_dim: ", spec.text_dim, " is outside [",
                                                   min_text_dim, ", ", limits.max_embedding_dim,
                                                   "]"));
  }

  const bool builtin_image = spec.image_model == perception::kBuiltinImageModel;
  if (spec.image_dim == 0) {
    if (!builtin_image) {
      return absl::InvalidArgumentError(absl::StrCat(
          "image_dim: required for the external image model \"", spec.image_model, "\""));
    }
    spec.image_dim = perception::kGridImageDim;
  }
  if (builtin_image && spec.image_dim != perception::kGridImageDim) {
    return absl::InvalidArgumentError(absl::StrCat("image_dim: the built-in image model has ",
                                                   perception::kGridImageDim, " dimensions, not ",
                                                   spec.image_dim));
  }
  if (spec.image_dim > limits.max_embedding_dim) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image_dim: ", spec.image_dim, " exceeds the limit of ", limits.max_embedding_dim));
  }
  return spec;
}

}  // namespace ella::engine
