#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ella::engine {

/// Simulation or wall-clock time in microseconds since the Unix epoch.
using TimeMicros = int64_t;

inline constexpr double kMicrosPerHour = 3.6e9;

/// A position in the simulator's world frame, in metres.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// Which embedding models an agent uses; fixed when the agent is created (DESIGN section 6).
struct EmbeddingSpec {
  std::string text_model;   ///< "ella-hash-text-v1" (built in) or an external model's name
  uint32_t text_dim = 0;    ///< values per text embedding
  std::string image_model;  ///< "ella-grid-image-v1" (built in) or an external model's name
  uint32_t image_dim = 0;   ///< values per image embedding
};

/// What a client gives to create an agent. Empty models select the built-in embedders and a zero
/// dimension selects the model's default dimension.
struct AgentSpec {
  std::string agent_id;  ///< 1-128 bytes of UTF-8: the partition key clients use
  std::string display_name;
  std::map<std::string, std::string> profile;
  EmbeddingSpec embedding;
};

/// A stored agent as reported to clients.
struct AgentInfo {
  std::string agent_id;
  std::string display_name;
  std::map<std::string, std::string> profile;
  EmbeddingSpec embedding;    ///< resolved: models named, dimensions non-zero
  TimeMicros created_at = 0;  ///< wall-clock time of creation
  uint64_t event_count = 0;   ///< episodic events currently stored
  /// Bytes the agent's records take in RocksDB before compression, per family (the byte quota
  /// counts their sum): events with their vectors and images, semantic records, spatial ones.
  uint64_t episodic_bytes = 0, semantic_bytes = 0, spatial_bytes = 0;
};

/// One episodic event (paper section 4.2): when, where, what.
struct Event {
  uint64_t event_id = 0;            ///< assigned by the engine; 0 on input
  TimeMicros created_at = 0;        ///< simulation time of the experience
  TimeMicros last_accessed_at = 0;  ///< simulation time; set to created_at on write
  std::optional<Vec3> location;     ///< absent: the position is unknown
  std::string place;
  std::string description;
  std::string image;                   ///< encoded PNG or JPEG bytes; empty = no image
  std::vector<float> text_embedding;   ///< empty = absent (computed on write when possible)
  std::vector<float> image_embedding;  ///< empty = absent (computed on write when possible)
  std::string kind;                    ///< e.g. observation, conversation
  std::vector<std::string> names;      ///< names involved: the link to semantic memory
  std::map<std::string, std::string> attributes;
};

/// Bounds on a creation-time range: created_after <= created_at < created_before.
struct TimeRange {
  std::optional<TimeMicros> created_after;   ///< inclusive
  std::optional<TimeMicros> created_before;  ///< exclusive
};

}  // namespace ella::engine
