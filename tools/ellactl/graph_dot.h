#pragma once

// Graphviz DOT of an agent's semantic graph, for people to look at.
#include <string>
#include <vector>

#include "ella/memory/v1/semantic_memory.pb.h"

namespace ella::tools {

/// One DOT digraph: a box per node (shape by type), an edge per item between nodes labelled with
/// its predicate, and literal-valued items listed inside their subject's box.
std::string GraphToDot(const std::vector<ella::memory::v1::Node>& nodes,
                       const std::vector<ella::memory::v1::KnowledgeItem>& items);

/// `text` as a DOT double-quoted string.
std::string DotQuote(const std::string& text);

}  // namespace ella::tools
