#pragma once

// Values of the name-centric semantic memory (paper section 4.1, DESIGN section 8).
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ella/engine/core/types.h"

namespace ella::engine {

/// A named thing the agent knows of: an agent, place, building, object, group, event, concept...
struct SemanticNode {
  std::string name;  ///< display form; identity is NameKey(name)
  std::string key;   ///< normalised lookup key (output; ignored on input)
  std::string type;  ///< free string; empty on update keeps the stored type, on create "other"
  std::string description;
  std::map<std::string, std::string> attributes;  ///< merged into the stored ones on update
  std::optional<Vec3> location;
  std::optional<TimeMicros> first_seen, last_seen;  ///< widened, never narrowed, on update
  std::vector<float> text_embedding;  ///< of "name: description"; computed when absent
  uint64_t item_count = 0;            ///< output: live items touching the node
};

enum class KnowledgeSource : int32_t {
  kUnspecified = 0,  ///< stored as kObservation
  kSeed = 1,
  kObservation = 2,
  kConversation = 3,
};

inline constexpr TimeMicros kOpenEnd = std::numeric_limits<TimeMicros>::max();

/// One fact: subject -predicate-> object (a node) or literal, valid over [valid_from, valid_to).
struct KnowledgeItem {
  uint64_t item_id = 0;  ///< assigned by the engine; 0 on input
  std::string subject;   ///< node name (output: the node's display name)
  std::string predicate;
  std::string object;          ///< node name; empty when object_literal is set
  std::string object_literal;  ///< a value that is not a node
  std::string text;            ///< derived from subject, predicate and object when empty
  KnowledgeSource source = KnowledgeSource::kUnspecified;
  uint64_t source_event_id = 0;
  std::optional<TimeMicros> learned_at;     ///< defaults to valid_from
  std::optional<TimeMicros> valid_from;     ///< defaults to learned_at
  std::optional<TimeMicros> valid_to;       ///< exclusive; absent: open
  float confidence = 0.0f;                  ///< (0, 1]; 0 means 1
  std::vector<float> text_embedding;        ///< computed from text when absent
  uint64_t superseded_by = 0;               ///< output
  std::optional<TimeMicros> superseded_at;  ///< output
};

struct PredicateSpec {
  std::string name;
  bool functional = false;
};

/// Which items a query considers. Lists match any of their values.
struct KnowledgeFilter {
  std::vector<std::string> node_types;  ///< the subject's or the object's type
  std::vector<std::string> predicates;
  std::vector<KnowledgeSource> sources;
  std::optional<TimeMicros> valid_at;  ///< absent: the wall clock at query time
  std::optional<TimeMicros> known_at;  ///< only items learned by then, closed as they were then
  bool any_validity = false;           ///< every item regardless of validity
};

struct ScoredKnowledge {
  KnowledgeItem item;
  double score = 0.0;
  double similarity = 0.0;  ///< cosine with the query
  double keywords = 0.0;    ///< share of the question's content words matched (multi-hop only)
  double graph = 0.0;       ///< walk mass arriving at the item's nodes (multi-hop only)
  double similarity_normalized = 0.0;
  double keywords_normalized = 0.0;
  double graph_normalized = 0.0;
};

struct KnowledgeQuery {
  std::string text;
  std::vector<float> text_embedding;  ///< instead of text
  uint32_t top_k = 10;
  KnowledgeFilter filter;
};

struct KnowledgeResult {
  std::vector<ScoredKnowledge> results;  ///< best first; ties to the newer item
  uint64_t candidates = 0;
  uint64_t elapsed_us = 0;
};

struct NeighborsQuery {
  std::string name;
  uint32_t hops = 1;       ///< >= 1
  uint32_t max_nodes = 0;  ///< 0: the engine's limit
  KnowledgeFilter filter;
};

struct NeighborsResult {
  std::vector<std::pair<SemanticNode, uint32_t>> nodes;  ///< with distance; by distance, key
  std::vector<KnowledgeItem> items;                      ///< items of nodes closer than hops, by id
  bool truncated = false;
};

struct MultiHopQuery {
  std::string text;
  std::vector<float> text_embedding;
  std::vector<std::string> seeds;  ///< names seeding the walk besides those found in text
  uint32_t top_k = 10;
  KnowledgeFilter filter;
  double similarity_weight = 1.0;  ///< >= 0: cosine of the item with the question's content
  double keyword_weight = 1.0;     ///< >= 0: content words matched by the item's text, predicate
                                   ///< and node types
  double graph_weight = 1.0;       ///< >= 0: walk mass at the item's nodes
  /// Probability that the walk jumps back to a seed at each step: higher keeps it nearer.
  static constexpr double kDefaultRestartProbability = 0.25;
  double restart_probability = kDefaultRestartProbability;
};

struct MultiHopResult {
  std::vector<ScoredKnowledge> results;
  std::vector<std::pair<SemanticNode, double>> nodes;  ///< reached nodes by mass, seeds excluded
  std::vector<std::string> seeds;                      ///< keys of the seed nodes
  uint64_t candidates = 0;
  uint64_t elapsed_us = 0;
};

struct AddKnowledgeResult {
  std::vector<uint64_t> item_ids;  ///< in request order; a repeated fact gets the known id
  std::vector<uint64_t> closed_item_ids;
  uint32_t created_nodes = 0;
  uint32_t unchanged_items = 0;  ///< items that repeated a known fact and wrote nothing
};

struct SeedImportResult {
  uint32_t nodes = 0;            ///< nodes created or updated
  uint32_t items = 0;            ///< items added
  uint32_t unchanged_items = 0;  ///< items already known from an earlier import
};

struct NodePage {
  std::vector<SemanticNode> nodes;
  std::string next_page_token;  ///< empty on the last page
};

}  // namespace ella::engine
