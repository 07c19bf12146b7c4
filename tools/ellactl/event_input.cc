#include "event_input.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "values.h"

namespace ella::tools {
namespace {

using nlohmann::json;
namespace v1 = ::ella::memory::v1;

absl::Status SetEventField(const std::string& key, const json& value,
                           const std::filesystem::path& base_dir, v1::Event& event) {
  if (key == "time" || key == "created_at") {
    ASSIGN_OR_RETURN(google::protobuf::Timestamp t, ParseTime(value.get<std::string>(), key));
    *event.mutable_created_at() = t;
  } else if (key == "location") {
    v1::Vec3* loc = event.mutable_location();
    if (value.is_array()) {
      if (value.size() < 2 || value.size() > 3) {
        return absl::InvalidArgumentError("location: expected [x, y] or [x, y, z]");
      }
      loc->set_x(value[0].get<double>());
      loc->set_y(value[1].get<double>());
      loc->set_z(value.size() == 3 ? value[2].get<double>() : 0.0);
    } else {
      loc->set_x(value.at("x").get<double>());
      loc->set_y(value.at("y").get<double>());
      loc->set_z(value.value("z", 0.0));
    }
  } else if (key == "place") {
    event.set_place(value.get<std::string>());
  } else if (key == "description") {
    event.set_description(value.get<std::string>());
  } else if (key == "kind") {
    event.set_kind(value.get<std::string>());
  } else if (key == "image") {
    std::filesystem::path path = value.get<std::string>();
    if (path.is_relative()) path = base_dir / path;
    ASSIGN_OR_RETURN(std::string bytes, ReadFile(path.string()));
    event.set_image(std::move(bytes));
  } else if (key == "names") {
    for (const json& name : value) event.add_names(name.get<std::string>());
  } else if (key == "attributes") {
    for (const auto& [k, v] : value.items())
      (*event.mutable_attributes())[k] = v.get<std::string>();
  } else if (key == "text_embedding") {
    for (const json& v : value) event.add_text_embedding(v.get<float>());
  } else if (key == "image_embedding") {
    for (const json& v : value) event.add_image_embedding(v.get<float>());
  } else {
    return absl::InvalidArgumentError(absl::StrCat("unknown key \"", key, "\""));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<v1::Event> EventFromArgs(const cli::Args& args) {
  v1::Event event;
  const std::optional<std::string> time = args.Get("time");
  if (!time) return absl::InvalidArgumentError("--time is required (e.g. 2025-05-01T09:00:00Z)");
  ASSIGN_OR_RETURN(google::protobuf::Timestamp t, ParseTime(*time, "time"));
  *event.mutable_created_at() = t;
  if (std::optional<std::string> loc = args.Get("location")) {
    ASSIGN_OR_RETURN(v1::Vec3 v, ParseLocation(*loc, "location"));
    *event.mutable_location() = v;
  }
  event.set_place(args.Get("place").value_or(""));
  event.set_description(args.Get("description").value_or(""));
  event.set_kind(args.Get("kind").value_or(""));
  for (const std::string& name : args.GetAll("name")) event.add_names(name);
  ASSIGN_OR_RETURN(auto attrs, ParsePairs(args.GetAll("attr"), "attr"));
  event.mutable_attributes()->insert(attrs.begin(), attrs.end());
  if (std::optional<std::string> image = args.Get("image")) {
    ASSIGN_OR_RETURN(std::string bytes, ReadFile(*image));
    event.set_image(std::move(bytes));
  }
  return event;
}

absl::StatusOr<std::vector<v1::Event>> EventsFromJsonLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  const std::filesystem::path base_dir = std::filesystem::path(path).parent_path();
  std::vector<v1::Event> events;
  std::string line;
  for (size_t line_no = 1; std::getline(in, line); ++line_no) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto where = [&](absl::string_view message) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":", line_no, ": ", message));
    };
    try {
      const json object = json::parse(line);
      if (!object.is_object()) return where("expected a JSON object");
      v1::Event event;
      for (const auto& [key, value] : object.items()) {
        if (absl::Status s = SetEventField(key, value, base_dir, event); !s.ok()) {
          return where(s.message());
        }
      }
      if (!event.has_created_at()) return where("\"time\" is required");
      events.push_back(std::move(event));
    } catch (const json::exception& e) {
      return where(e.what());
    }
  }
  return events;
}

}  // namespace ella::tools
