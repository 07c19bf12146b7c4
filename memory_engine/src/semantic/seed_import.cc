#include "semantic/seed_import.h"

#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

using Json = nlohmann::json;

absl::Status Invalid(absl::string_view path, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": ", what));
}

/// A string member ("" when absent); INVALID_ARGUMENT when present with another type.
absl::StatusOr<std::string> StringField(const Json& object, const char* name,
                                        const std::string& path) {
  auto it = object.find(name);
  if (it == object.end() || it->is_null()) return std::string();
  if (!it->is_string()) return Invalid(absl::StrCat(path, ".", name), "expected a string");
  return it->get<std::string>();
}

absl::StatusOr<const Json*> ArrayField(const Json& object, const char* name,
                                       const std::string& path) {
  static const Json kEmpty = Json::array();
  auto it = object.find(name);
  if (it == object.end() || it->is_null()) return &kEmpty;
  if (!it->is_array()) return Invalid(absl::StrCat(path, ".", name), "expected an array");
  return &*it;
}

class Planner {
 public:
  explicit Planner(TimeMicros time) : time_(time) {}

  void Node(std::string name, std::string type, std::string description, std::string path,
            std::map<std::string, std::string> attributes = {},
            std::optional<Vec3> location = std::nullopt) {
    SemanticNode node;
    node.name = std::move(name);
    node.type = std::move(type);
    node.description = std::move(description);
    node.attributes = std::move(attributes);
    node.location = location;
    plan_.nodes.emplace_back(std::move(node), std::move(path));
  }

  /// An empty `text` is derived when the item is prepared (DerivedItemText).
  void Item(std::string subject, std::string predicate, std::string object, std::string literal,
            std::string text, std::string path, float confidence = 1.0f) {
    KnowledgeItem item;
    item.subject = std::move(subject);
    item.predicate = std::move(predicate);
    item.object = std::move(object);
    item.object_literal = std::move(literal);
    item.text = std::move(text);
    item.source = KnowledgeSource::kSeed;
    item.learned_at = time_;
    item.valid_from = time_;
    item.confidence = confidence;
    plan_.items.emplace_back(std::move(item), std::move(path));
  }

  SeedPlan Take() {
    plan_.predicates = {{"lives_at", true}, {"meets_at", true}};
    return std::move(plan_);
  }

 private:
  TimeMicros time_;
  SeedPlan plan_;
};

absl::StatusOr<std::optional<Vec3>> LocationField(const Json& object, const std::string& path) {
  auto it = object.find("location");
  if (it == object.end() || it->is_null()) return std::optional<Vec3>();
  const std::string field = absl::StrCat(path, ".location");
  if (!it->is_array() || (it->size() != 2 && it->size() != 3)) {
    return Invalid(field, "expected [x, y] or [x, y, z] in metres");
  }
  double v[3] = {0.0, 0.0, 0.0};
  for (size_t i = 0; i < it->size(); ++i) {
    if (!(*it)[i].is_number()) return Invalid(field, "expected numbers");
    v[i] = (*it)[i].get<double>();
  }
  return std::optional<Vec3>(Vec3{v[0], v[1], v[2]});
}

/// known_places: a place node each, with its building (a node and a located_in item) and
/// its type (a place_type item).
absl::Status PlanPlaces(const Json& doc, Planner& plan) {
  ASSIGN_OR_RETURN(const Json* places, ArrayField(doc, "known_places", "json"));
  for (size_t i = 0; i < places->size(); ++i) {
    const Json& p = (*places)[i];
    const std::string path = absl::StrCat("json.known_places[", i, "]");
    if (!p.is_object()) return Invalid(path, "expected an object");
    absl::StatusOr<std::string> name = StringField(p, "name", path);
    absl::StatusOr<std::string> building = StringField(p, "building", path);
    absl::StatusOr<std::string> type = StringField(p, "type", path);
    absl::StatusOr<std::string> description = StringField(p, "description", path);
    absl::StatusOr<std::optional<Vec3>> location = LocationField(p, path);
    for (const absl::Status& s : {name.status(), building.status(), type.status(),
                                  description.status(), location.status()}) {
      if (!s.ok()) return s;
    }
    if (name->empty()) return Invalid(absl::StrCat(path, ".name"), "required");
    std::map<std::string, std::string> attributes;
    if (!building->empty()) attributes["building"] = *building;
    if (!type->empty()) attributes["place_type"] = *type;
    plan.Node(*name, "place", *description, path, attributes, *location);
    if (!building->empty()) {
      plan.Node(*building, "building", "", path, {}, *location);
      plan.Item(*name, "located_in", *building, "", "", path);
    }
    if (!type->empty()) {
      plan.Item(*name, "place_type", "", *type, "", path);
    }
  }
  return absl::OkStatus();
}

/// living_place: the place node and the agent's lives_at item.
absl::Status PlanHome(const Json& doc, const std::string& self, Planner& plan) {
  ASSIGN_OR_RETURN(std::string home, StringField(doc, "living_place", "json"));
  if (!home.empty()) {
    plan.Node(home, "place", "", "json.living_place");
    plan.Item(self, "lives_at", home, "", "", "json.living_place");
  }
  return absl::OkStatus();
}

/// familiar_agents: an agent node each and the agent's knows item, with the relation in its
/// text.
absl::Status PlanFamiliarAgents(const Json& doc, const std::string& self, Planner& plan) {
  ASSIGN_OR_RETURN(const Json* agents, ArrayField(doc, "familiar_agents", "json"));
  for (size_t i = 0; i < agents->size(); ++i) {
    const Json& a = (*agents)[i];
    const std::string path = absl::StrCat("json.familiar_agents[", i, "]");
    if (!a.is_object()) return Invalid(path, "expected an object");
    absl::StatusOr<std::string> name = StringField(a, "name", path);
    absl::StatusOr<std::string> description = StringField(a, "description", path);
    absl::StatusOr<std::string> relation = StringField(a, "relation", path);
    for (const absl::Status& s : {name.status(), description.status(), relation.status()}) {
      if (!s.ok()) return s;
    }
    if (name->empty()) return Invalid(absl::StrCat(path, ".name"), "required");
    plan.Node(*name, "agent", *description, path);
    plan.Item(self, "knows", *name, "",
              relation->empty() ? "" : absl::StrCat(self, " knows ", *name, " (", *relation, ")."),
              path);
  }
  return absl::OkStatus();
}

/// groups: a group node each, its meets_at place and a member_of item per member.
absl::Status PlanGroups(const Json& doc, Planner& plan) {
  ASSIGN_OR_RETURN(const Json* groups, ArrayField(doc, "groups", "json"));
  for (size_t i = 0; i < groups->size(); ++i) {
    const Json& g = (*groups)[i];
    const std::string path = absl::StrCat("json.groups[", i, "]");
    if (!g.is_object()) return Invalid(path, "expected an object");
    absl::StatusOr<std::string> name = StringField(g, "name", path);
    absl::StatusOr<std::string> description = StringField(g, "description", path);
    absl::StatusOr<std::string> place = StringField(g, "place", path);
    absl::StatusOr<const Json*> members = ArrayField(g, "members", path);
    for (const absl::Status& s :
         {name.status(), description.status(), place.status(), members.status()}) {
      if (!s.ok()) return s;
    }
    if (name->empty()) return Invalid(absl::StrCat(path, ".name"), "required");
    plan.Node(*name, "group", *description, path);
    if (!place->empty()) {
      plan.Node(*place, "place", "", path);
      plan.Item(*name, "meets_at", *place, "", "", path);
    }
    for (size_t m = 0; m < (*members)->size(); ++m) {
      const Json& member = (**members)[m];
      const std::string member_path = absl::StrCat(path, ".members[", m, "]");
      if (!member.is_string() || member.get<std::string>().empty()) {
        return Invalid(member_path, "expected a non-empty name");
      }
      const std::string who = member.get<std::string>();
      plan.Node(who, "agent", "", member_path);
      plan.Item(who, "member_of", *name, "", "", member_path);
    }
  }
  return absl::OkStatus();
}

/// knowledge: free items; an empty subject is the agent.
absl::Status PlanKnowledge(const Json& doc, const std::string& self, Planner& plan) {
  ASSIGN_OR_RETURN(const Json* knowledge, ArrayField(doc, "knowledge", "json"));
  for (size_t i = 0; i < knowledge->size(); ++i) {
    const Json& k = (*knowledge)[i];
    const std::string path = absl::StrCat("json.knowledge[", i, "]");
    if (!k.is_object()) return Invalid(path, "expected an object");
    absl::StatusOr<std::string> subject = StringField(k, "subject", path);
    absl::StatusOr<std::string> predicate = StringField(k, "predicate", path);
    absl::StatusOr<std::string> object = StringField(k, "object", path);
    absl::StatusOr<std::string> value = StringField(k, "value", path);
    absl::StatusOr<std::string> text_field = StringField(k, "text", path);
    for (const absl::Status& s : {subject.status(), predicate.status(), object.status(),
                                  value.status(), text_field.status()}) {
      if (!s.ok()) return s;
    }
    float confidence = 1.0f;
    if (auto c = k.find("confidence"); c != k.end() && !c->is_null()) {
      if (!c->is_number()) return Invalid(absl::StrCat(path, ".confidence"), "expected a number");
      confidence = c->get<float>();
    }
    plan.Item(subject->empty() ? self : *subject, *predicate, *object, *value, *text_field, path,
              confidence);
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<SeedPlan> PlanSeedImport(absl::string_view text, TimeMicros time) {
  Json doc = Json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Invalid("json", "not a valid JSON document");
  if (!doc.is_object()) return Invalid("json", "expected an object");
  Planner plan(time);

  ASSIGN_OR_RETURN(std::string self, StringField(doc, "name", "json"));
  if (self.empty()) return Invalid("json.name", "required: the agent's own name");
  ASSIGN_OR_RETURN(std::string self_description, StringField(doc, "description", "json"));
  plan.Node(self, "agent", self_description, "json");
  RETURN_IF_ERROR(PlanPlaces(doc, plan));
  RETURN_IF_ERROR(PlanHome(doc, self, plan));
  RETURN_IF_ERROR(PlanFamiliarAgents(doc, self, plan));
  RETURN_IF_ERROR(PlanGroups(doc, plan));
  RETURN_IF_ERROR(PlanKnowledge(doc, self, plan));
  return plan.Take();
}

}  // namespace ella::engine
