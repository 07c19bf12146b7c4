#include "graph_dot.h"

#include <map>

#include "absl/strings/str_cat.h"

namespace ella::tools {
namespace {

const char* ShapeOf(const std::string& type) {
  static const std::map<std::string, const char*> kShapes = {
      {"agent", "ellipse"}, {"place", "house"}, {"building", "box3d"},
      {"group", "hexagon"}, {"object", "box"},  {"event", "note"}};
  auto it = kShapes.find(type);
  return it == kShapes.end() ? "box" : it->second;
}

}  // namespace

std::string DotQuote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out.push_back(c);
    }
  }
  return out + "\"";
}

std::string GraphToDot(const std::vector<ella::memory::v1::Node>& nodes,
                       const std::vector<ella::memory::v1::KnowledgeItem>& items) {
  std::map<std::string, std::vector<std::string>> literals;  // node name -> "predicate: value"
  for (const auto& item : items) {
    if (item.object().empty()) {
      literals[item.subject()].push_back(
          absl::StrCat(item.predicate(), ": ", item.object_literal()));
    }
  }
  std::string dot =
      "digraph semantic_memory {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n"
      "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  for (const auto& node : nodes) {
    std::string label = absl::StrCat(node.name(), "\n(", node.type(), ")");
    for (const std::string& l : literals[node.name()]) absl::StrAppend(&label, "\n", l);
    absl::StrAppend(&dot, "  ", DotQuote(node.key()), " [label=", DotQuote(label),
                    ", shape=", ShapeOf(node.type()), "];\n");
  }
  std::map<std::string, std::string> key_of;
  for (const auto& node : nodes) key_of[node.name()] = node.key();
  for (const auto& item : items) {
    if (item.object().empty()) continue;
    auto from = key_of.find(item.subject());
    auto to = key_of.find(item.object());
    if (from == key_of.end() || to == key_of.end()) continue;
    absl::StrAppend(&dot, "  ", DotQuote(from->second), " -> ", DotQuote(to->second),
                    " [label=", DotQuote(item.predicate()), "];\n");
  }
  return dot + "}\n";
}

}  // namespace ella::tools
