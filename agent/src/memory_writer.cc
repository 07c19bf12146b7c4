#include "memory_writer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "memory_views.h"

namespace ella::agent {
namespace {

/// The frame as a PNG; empty when it has no RGB of the right size.
std::string Png(const sim::v1::Observation& o) {
  const size_t bytes = size_t{o.width()} * o.height() * 3;
  if (bytes == 0 || o.rgb().size() != bytes) return "";
  cv::Mat rgb(static_cast<int>(o.height()), static_cast<int>(o.width()), CV_8UC3,
              const_cast<char*>(o.rgb().data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) return "";
  return std::string(png.begin(), png.end());
}

std::string Where(const std::string& place) { return place.empty() ? "outdoors" : "at " + place; }

}  // namespace

absl::StatusOr<absl::Time> SimTimeOf(const sim::v1::Observation& observation) {
  absl::Time t;
  std::string error;
  if (!absl::ParseTime("%Y-%m-%dT%H:%M:%S", observation.current_time(), absl::UTCTimeZone(), &t,
                       &error)) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation.current_time: \"", observation.current_time(), "\": ", error));
  }
  return t;
}

MemoryWriter::MemoryWriter(std::string self, const MemoryWriterConfig& config)
    : self_(std::move(self)), config_(config) {}

bool MemoryWriter::News(const std::string& name, absl::Time now) {
  auto [it, inserted] = last_seen_.try_emplace(name, now);
  const bool news = inserted || now - it->second >= config_.seen_again_after;
  it->second = now;
  return news;
}

v1::Event MemoryWriter::At(const sim::v1::Observation& where, absl::Time now, std::string kind,
                           std::string description) const {
  v1::Event e;
  *e.mutable_created_at() = TimestampOf(now);
  if (where.extrinsics_size() == 16) {  // the camera's position: the translation column
    e.mutable_location()->set_x(where.extrinsics(3));
    e.mutable_location()->set_y(where.extrinsics(7));
    e.mutable_location()->set_z(where.extrinsics(11));
  }
  e.set_place(where.current_place());
  e.set_kind(std::move(kind));
  e.set_description(std::move(description));
  return e;
}

std::vector<v1::Event> MemoryWriter::EventsOf(const sim::v1::Observation& o,
                                              const FramePerception& seen, absl::Time now) {
  std::vector<v1::Event> events;
  if (!started_ || o.current_place() != place_) {
    const std::string description = !o.current_place().empty()
                                        ? absl::StrCat("entered ", o.current_place())
                                    : started_ ? absl::StrCat("left ", place_)
                                               : "set out outdoors";
    events.push_back(At(o, now, "movement", description));
    if (!o.current_place().empty()) events.back().add_names(o.current_place());
    started_ = true;
    place_ = o.current_place();
  }
  std::vector<std::string> new_agents, new_objects;
  for (const std::string& a : seen.agents_in_view) {
    if (a != self_ && News(a, now)) new_agents.push_back(a);
  }
  for (const std::string& item : seen.objects_in_view) {
    if (News(item, now)) new_objects.push_back(item);
  }
  const std::string image =
      (config_.images && (!new_agents.empty() || !new_objects.empty())) ? Png(o) : std::string();
  for (const auto& [names, what] : {std::pair{&new_agents, "met"}, {&new_objects, "saw"}}) {
    if (names->empty()) continue;
    v1::Event e =
        At(o, now, "observation",
           absl::StrCat(what, " ", absl::StrJoin(*names, ", "), " ", Where(o.current_place())));
    for (const std::string& n : *names) e.add_names(n);
    e.set_image(image);
    events.push_back(std::move(e));
  }
  for (const sim::v1::SpeechEvent& heard : o.events()) {
    if (heard.speaker() == self_ || heard.content().empty()) continue;
    v1::Event e =
        At(o, now, "conversation", absl::StrCat(heard.speaker(), " said: ", heard.content()));
    e.add_names(heard.speaker());
    events.push_back(std::move(e));
  }
  return events;
}

v1::Event MemoryWriter::ConversationEvent(const std::string& summary,
                                          const std::vector<std::string>& participants,
                                          const sim::v1::Observation& where, absl::Time now) const {
  v1::Event e = At(where, now, "conversation", summary);
  for (const std::string& p : participants) e.add_names(p);
  return e;
}

v1::Event MemoryWriter::ActionEvent(const std::string& description,
                                    const sim::v1::Observation& where, absl::Time now) const {
  return At(where, now, "action", description);
}

}  // namespace ella::agent
