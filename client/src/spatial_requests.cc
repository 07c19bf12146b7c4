#include "ella/client/spatial_requests.h"

namespace ella::client {

v1::IntegrateVoxelsRequest IntegrateVoxelsRequestOf(const std::string& agent_id,
                                                    const std::string& place,
                                                    const perception::VoxelDelta& delta) {
  v1::IntegrateVoxelsRequest r;
  r.set_agent_id(agent_id);
  r.set_place(place);
  r.set_voxel_size_m(delta.voxel_size_m);
  for (const perception::BlockDelta& block : delta.blocks) {
    v1::VoxelBlock* b = r.add_blocks();
    b->set_x(block.block.x);
    b->set_y(block.block.y);
    b->set_z(block.block.z);
    std::string* colors = b->mutable_colors();
    colors->reserve(3 * block.voxels.size());
    for (const perception::VoxelSample& s : block.voxels) {
      b->add_indices(s.index);
      b->add_hits(s.hits);
      colors->push_back(static_cast<char>(s.r));
      colors->push_back(static_cast<char>(s.g));
      colors->push_back(static_cast<char>(s.b));
    }
  }
  return r;
}

v1::ObserveObjectsRequest ObserveObjectsRequestOf(
    const std::string& agent_id, const std::string& place, int64_t seconds,
    const std::vector<perception::ObjectCandidate>& candidates) {
  v1::ObserveObjectsRequest r;
  r.set_agent_id(agent_id);
  r.set_place(place);
  r.mutable_time()->set_seconds(seconds);
  for (const perception::ObjectCandidate& c : candidates) {
    v1::ObjectObservation* o = r.add_observations();
    o->set_tag(c.tag);
    for (const Eigen::Vector3f& p : c.points) {
      o->add_points(p.x());
      o->add_points(p.y());
      o->add_points(p.z());
    }
    o->mutable_feature()->Add(c.feature.begin(), c.feature.end());
  }
  return r;
}

}  // namespace ella::client
