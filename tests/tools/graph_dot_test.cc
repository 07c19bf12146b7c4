#include "graph_dot.h"

#include <gtest/gtest.h>

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

TEST(GraphDotTest, NodesEdgesAndLiteralsAppearQuoted) {
  std::vector<v1::Node> nodes(2);
  nodes[0].set_name("Bob \"the baker\"");
  nodes[0].set_key("bob the baker");
  nodes[0].set_type("agent");
  nodes[1].set_name("Red Team");
  nodes[1].set_key("red team");
  nodes[1].set_type("group");
  std::vector<v1::KnowledgeItem> items(3);
  items[0].set_subject("Bob \"the baker\"");
  items[0].set_predicate("member_of");
  items[0].set_object("Red Team");
  items[1].set_subject("Bob \"the baker\"");
  items[1].set_predicate("likes");
  items[1].set_object_literal("jazz");
  items[2].set_subject("Red Team");
  items[2].set_predicate("meets_at");
  items[2].set_object("Nowhere");  // not among the nodes: left out
  const std::string dot = GraphToDot(nodes, items);
  EXPECT_EQ(dot.rfind("digraph semantic_memory {", 0), 0u);
  EXPECT_NE(dot.find("\"bob the baker\" -> \"red team\" [label=\"member_of\"]"), std::string::npos)
      << dot;
  EXPECT_NE(dot.find("label=\"Bob \\\"the baker\\\"\\n(agent)\\nlikes: jazz\", shape=ellipse"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("shape=hexagon"), std::string::npos);
  EXPECT_EQ(dot.find("Nowhere"), std::string::npos);
  EXPECT_EQ(dot.back(), '\n');
}

}  // namespace
}  // namespace ella::tools
