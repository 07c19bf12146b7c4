#include "core/key_codec.h"

namespace ella::engine::keys {

void AppendBigEndian32(uint32_t v, std::string& out) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>(v >> shift));
}

void AppendBigEndian64(uint64_t v, std::string& out) {
  for (int shift = 56; shift >= 0; shift -= 8) out.push_back(static_cast<char>(v >> shift));
}

uint32_t ReadBigEndian32(std::string_view bytes) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[i]);
  return v;
}

uint64_t ReadBigEndian64(std::string_view bytes) {
  uint64_t v = 0;
  for (size_t i = 0; i < 8; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[i]);
  return v;
}

std::string AgentPrefix(uint32_t agent) {
  std::string key;
  AppendBigEndian32(agent, key);
  return key;
}

std::string ImportMarker(uint32_t agent) {
  std::string key = kImportMarkerPrefix;
  AppendBigEndian32(agent, key);
  return key;
}

std::string AgentPrefixEnd(uint32_t agent) {
  // Internal ids are allocated below UINT32_MAX, so agent + 1 never wraps.
  return AgentPrefix(agent + 1);
}

std::string EventKey(uint32_t agent, uint64_t event) {
  std::string key;
  key.reserve(kEventKeyBytes);
  AppendBigEndian32(agent, key);
  AppendBigEndian64(event, key);
  return key;
}

std::string VectorKey(uint32_t agent, uint64_t event, Modality modality) {
  std::string key = EventKey(agent, event);
  key.push_back(static_cast<char>(modality));
  return key;
}

std::optional<EventKeyParts> ParseEventKey(std::string_view key) {
  if (key.size() != kEventKeyBytes && key.size() != kEventKeyBytes + 1) return std::nullopt;
  EventKeyParts parts;
  parts.agent = ReadBigEndian32(key);
  parts.event = ReadBigEndian64(key.substr(kAgentPrefixBytes));
  if (key.size() == kEventKeyBytes + 1) {
    const auto m = static_cast<uint8_t>(key[kEventKeyBytes]);
    if (m > static_cast<uint8_t>(Modality::kImage)) return std::nullopt;
    parts.modality = static_cast<Modality>(m);
  }
  return parts;
}

}  // namespace ella::engine::keys
