#pragma once

// Keys and records of the semantic family. Every key is agent (4 bytes) | tag | rest, so one
// agent's semantic memory is one prefix range and each kind of record one sub-range:
//   'm'                 -> SemanticMetaRecord (item id counter)
//   'n' | node key      -> NodeRecord
//   'i' | item id (BE8) -> KnowledgeItemRecord
//   'p' | predicate     -> PredicateRecord
#include <string>
#include <string_view>

#include "ella/engine/semantic/semantic_types.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {

namespace semantic_keys {
inline constexpr char kMeta = 'm', kNode = 'n', kItem = 'i', kPredicate = 'p';
std::string Meta(uint32_t agent);
std::string Node(uint32_t agent, std::string_view key);
std::string Item(uint32_t agent, uint64_t item_id);
std::string Predicate(uint32_t agent, std::string_view predicate);
/// The first key of a tag's sub-range and the first key past it.
std::string TagBegin(uint32_t agent, char tag);
std::string TagEnd(uint32_t agent, char tag);
}  // namespace semantic_keys

ella::memory::storage::NodeRecord ToNodeRecord(const SemanticNode& node);
SemanticNode FromNodeRecord(const ella::memory::storage::NodeRecord& record, std::string key);

/// subject and object hold node keys; the store replaces them with display names.
ella::memory::storage::KnowledgeItemRecord ToItemRecord(const KnowledgeItem& item,
                                                        const std::string& subject_key,
                                                        const std::string& object_key);
KnowledgeItem FromItemRecord(const ella::memory::storage::KnowledgeItemRecord& record,
                             uint64_t item_id);

}  // namespace ella::engine
