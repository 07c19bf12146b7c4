#include "perception_step.h"

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::agent {
namespace {

/// Little-endian 4-byte values (the simulator's wire format; this is a little-endian machine).
template <typename T>
std::vector<T> Unpack(const std::string& bytes) {
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

absl::Status CheckSize(const std::string& bytes, size_t expected, const char* field) {
  if (bytes.size() == expected) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("observation.", field, ": expected ", expected,
                                                 " bytes for the frame, got ", bytes.size()));
}

void AddOnce(std::vector<std::string>& list, const std::string& name) {
  if (std::find(list.begin(), list.end(), name) == list.end()) list.push_back(name);
}

}  // namespace

absl::StatusOr<perception::RgbdFrame> FrameOf(const sim::v1::Observation& o) {
  const size_t pixels = size_t{o.width()} * o.height();
  if (pixels == 0) return absl::InvalidArgumentError("observation: the frame has no pixels");
  RETURN_IF_ERROR(CheckSize(o.rgb(), pixels * 3, "rgb"));
  RETURN_IF_ERROR(CheckSize(o.depth(), pixels * 4, "depth"));
  if (o.extrinsics_size() != 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation.extrinsics: expected 16 values, got ", o.extrinsics_size()));
  }
  perception::RgbdFrame frame;
  frame.width = o.width();
  frame.height = o.height();
  frame.rgb.assign(o.rgb().begin(), o.rgb().end());
  frame.depth = Unpack<float>(o.depth());
  frame.fov_deg = o.fov_deg();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) frame.extrinsic(r, c) = o.extrinsics(r * 4 + c);
  }
  frame.extrinsic_kind = perception::ExtrinsicKind::kCameraToWorld;
  frame.axes = perception::CameraAxes::kOpenCv;
  return frame;
}

FramePerception ViewOf(const sim::v1::Observation& o) {
  FramePerception out;
  out.place = o.current_place();
  for (const sim::v1::SegmentLabel& label : o.labels()) {
    if (label.id() <= 0 || label.name().empty()) continue;
    if (label.type() == "agent") AddOnce(out.agents_in_view, label.name());
    if (label.type() == "item") AddOnce(out.objects_in_view, label.name());
  }
  return out;
}

PerceptionStep::PerceptionStep(const PerceptionConfig& config)
    : config_(config),
      outdoor_({config.outdoor_voxel_size_m, config.depth}),
      indoor_({config.indoor_voxel_size_m, config.depth}) {
  config_.objects.allow_absent_labels = true;  // the label table lists what is in view only
  config_.objects.depth = config.depth;
}

absl::StatusOr<FramePerception> PerceptionStep::Perceive(const sim::v1::Observation& o) {
  ASSIGN_OR_RETURN(perception::RgbdFrame frame, FrameOf(o));
  const size_t pixels = size_t{o.width()} * o.height();
  RETURN_IF_ERROR(CheckSize(o.segmentation(), pixels * 4, "segmentation"));
  const std::vector<int32_t> ids = Unpack<int32_t>(o.segmentation());

  FramePerception out;
  out.place = o.current_place();
  perception::LabelledMasks masks;
  masks.labels.resize(pixels);
  std::vector<int32_t> agent_ids;
  for (const sim::v1::SegmentLabel& label : o.labels()) {
    if (label.id() <= 0 || label.name().empty()) continue;
    if (label.type() == "agent") {
      masks.tags[static_cast<uint32_t>(label.id())] = label.name();
      agent_ids.push_back(label.id());
      AddOnce(out.agents_in_view, label.name());
    } else if (label.type() == "item") {
      masks.tags[static_cast<uint32_t>(label.id())] = label.name();
      AddOnce(out.objects_in_view, label.name());
    } else if (label.type() == "building") {
      masks.tags[static_cast<uint32_t>(label.id())] = "building";
    }
  }
  std::vector<uint8_t> keep(pixels, 1);
  for (size_t i = 0; i < pixels; ++i) {
    masks.labels[i] = ids[i] > 0 ? static_cast<uint32_t>(ids[i]) : 0;
    if (std::find(agent_ids.begin(), agent_ids.end(), ids[i]) != agent_ids.end()) keep[i] = 0;
  }
  perception::VolumeIntegrator& integrator = out.place.empty() ? outdoor_ : indoor_;
  ASSIGN_OR_RETURN(out.delta, integrator.Integrate(frame, &keep));
  ASSIGN_OR_RETURN(out.objects, perception::ExtractObjectCandidates(frame, masks, config_.objects));
  return out;
}

}  // namespace ella::agent
