#pragma once

// Key layout (DESIGN section 4). Every per-agent key starts with the agent's internal id as 4
// big-endian bytes, so one agent's records are one contiguous range (prefix extractor, range
// delete); event ids follow as 8 big-endian bytes, so iteration is in creation order.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ella::engine::keys {

inline constexpr size_t kAgentPrefixBytes = 4;
inline constexpr size_t kEventKeyBytes = kAgentPrefixBytes + 8;

/// Which embedding a vectors-family key holds; the last key byte.
enum class Modality : uint8_t { kText = 0, kImage = 1 };

void AppendBigEndian32(uint32_t v, std::string& out);
void AppendBigEndian64(uint64_t v, std::string& out);
uint32_t ReadBigEndian32(std::string_view bytes);  ///< bytes.size() >= 4
uint64_t ReadBigEndian64(std::string_view bytes);  ///< bytes.size() >= 8

/// The prefix of all of an agent's records, and the first key past them.
std::string AgentPrefix(uint32_t agent);
std::string AgentPrefixEnd(uint32_t agent);

/// meta family: marks an import in progress under the agent's internal id, so that records an
/// interrupted import wrote are deleted when the engine next opens.
inline constexpr char kImportMarkerPrefix[] = "import_in_progress/";
std::string ImportMarker(uint32_t agent);

/// events, access and blobs families: agent | event.
std::string EventKey(uint32_t agent, uint64_t event);
/// vectors family: agent | event | modality.
std::string VectorKey(uint32_t agent, uint64_t event, Modality modality);

struct EventKeyParts {
  uint32_t agent = 0;
  uint64_t event = 0;
  std::optional<Modality> modality;  ///< set for vector keys
};
/// Parses an event or vector key; nullopt when the key has another shape.
std::optional<EventKeyParts> ParseEventKey(std::string_view key);

}  // namespace ella::engine::keys
