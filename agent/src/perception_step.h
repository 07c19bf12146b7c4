#pragma once

// What the agent makes of one observation (oracle perception, as the paper's "oracle
// perception" row): the frame's voxels for its current place, with the agents in view left
// out (they move), and one object candidate per labelled item, building and agent in view.
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/perception/camera.h"
#include "ella/perception/object_candidates.h"
#include "ella/perception/volume_integrator.h"
#include "ella/sim/v1/simulator.pb.h"

namespace ella::agent {

struct PerceptionConfig {
  double outdoor_voxel_size_m = 0.1;    ///< the town's open space
  double indoor_voxel_size_m = 0.05;    ///< inside a place (finer, for its furniture)
  perception::DepthConfig depth;        ///< depth bounds of the points used
  perception::CandidateConfig objects;  ///< object candidates (allow_absent_labels is forced on)
};

struct FramePerception {
  std::string place;                                 ///< where the frame was taken; "" outdoors
  perception::VoxelDelta delta;                      ///< without the agents' pixels
  std::vector<perception::ObjectCandidate> objects;  ///< tag: the item's or agent's name,
                                                     ///< "building" for buildings
  std::vector<std::string> agents_in_view;           ///< by name, each once
  std::vector<std::string> objects_in_view;          ///< items by name, each once
};

/// The observation's camera frame; INVALID_ARGUMENT naming the observation field that does not
/// fit its width and height.
absl::StatusOr<perception::RgbdFrame> FrameOf(const sim::v1::Observation& observation);

/// Who and what is in view, from the label table alone (frames that are not integrated).
FramePerception ViewOf(const sim::v1::Observation& observation);

/// One agent's perception: keeps a volume integrator per voxel size between frames.
class PerceptionStep {
 public:
  explicit PerceptionStep(const PerceptionConfig& config);

  absl::StatusOr<FramePerception> Perceive(const sim::v1::Observation& observation);

 private:
  PerceptionConfig config_;
  perception::VolumeIntegrator outdoor_, indoor_;
};

}  // namespace ella::agent
