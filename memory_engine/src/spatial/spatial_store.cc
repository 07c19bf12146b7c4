// SpatialStore: loading and writes (voxel deltas, object observations). Queries are in
// spatial_queries.cc.
#include "ella/engine/spatial/spatial_store.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "core/agent_state.h"
#include "core/key_codec.h"
#include "core/rocks_storage.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/perception/voxel_merge.h"
#include "spatial/spatial_codec.h"
#include "spatial/spatial_support.h"

namespace ella::engine {
namespace {

using perception::BlockDelta;
using perception::BlockIndex;
using perception::VoxelSample;
namespace storage_pb = ella::memory::storage;

constexpr double kMinVoxelSize = 0.005;            ///< 5 mm: finer is beyond any depth sensor here
constexpr size_t kLoadColumnsPerUpdate = 1 << 20;  ///< voxel columns per occupancy update at load

/// Checks a voxel delta and returns its blocks sorted by index, each block's voxels sorted.
absl::StatusOr<std::vector<BlockDelta>> ValidateDelta(const perception::VoxelDelta& delta,
                                                      const EngineLimits& limits,
                                                      const OccupancyConfig& occupancy) {
  if (!std::isfinite(delta.voxel_size_m) || delta.voxel_size_m < kMinVoxelSize ||
      delta.voxel_size_m > occupancy.cell_size_m) {
    return absl::InvalidArgumentError(absl::StrCat(
        "voxel_size_m: must be between ", kMinVoxelSize, " and the occupancy cell size ",
        occupancy.cell_size_m, " m, got ", delta.voxel_size_m));
  }
  if (delta.blocks.size() > limits.max_voxel_blocks_per_batch) {
    return absl::ResourceExhaustedError(absl::StrCat("blocks: ", delta.blocks.size(),
                                                     " blocks exceed the limit of ",
                                                     limits.max_voxel_blocks_per_batch));
  }
  constexpr int64_t kMaxBlock = perception::kMaxVoxelCoord / perception::kBlockSide;
  std::vector<BlockDelta> blocks = delta.blocks;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const BlockIndex& b = blocks[i].block;
    if (std::max({std::abs(int64_t{b.x}), std::abs(int64_t{b.y}), std::abs(int64_t{b.z})}) >
        kMaxBlock) {
      return absl::InvalidArgumentError(
          absl::StrCat("blocks[", i, "].index: beyond +-", kMaxBlock, " blocks"));
    }
    std::vector<VoxelSample>& voxels = blocks[i].voxels;
    if (voxels.empty() || voxels.size() > perception::kVoxelsPerBlock) {
      return absl::InvalidArgumentError(absl::StrCat("blocks[", i, "].voxels: expected 1 to ",
                                                     perception::kVoxelsPerBlock, ", got ",
                                                     voxels.size()));
    }
    std::sort(voxels.begin(), voxels.end(),
              [](const VoxelSample& a, const VoxelSample& c) { return a.index < c.index; });
    for (size_t v = 0; v < voxels.size(); ++v) {
      if (voxels[v].index >= perception::kVoxelsPerBlock || voxels[v].hits == 0 ||
          (v > 0 && voxels[v - 1].index == voxels[v].index)) {
        return absl::InvalidArgumentError(
            absl::StrCat("blocks[", i, "].voxels: index ", voxels[v].index,
                         voxels[v].hits == 0 ? " has no hits" : " is out of range or repeated"));
      }
    }
  }
  std::sort(blocks.begin(), blocks.end(),
            [](const BlockDelta& a, const BlockDelta& b) { return a.block < b.block; });
  for (size_t i = 1; i < blocks.size(); ++i) {
    if (blocks[i - 1].block == blocks[i].block) {
      return absl::InvalidArgumentError(absl::StrCat("blocks: block (", blocks[i].block.x, ", ",
                                                     blocks[i].block.y, ", ", blocks[i].block.z,
                                                     ") appears twice"));
    }
  }
  return blocks;
}

absl::Status ValidateObservation(const ObjectObservation& o, const EngineLimits& limits,
                                 const std::string& field) {
  if (o.tag.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".tag: empty"));
  RETURN_IF_ERROR(ValidateString(o.tag, limits.max_short_string_bytes, field + ".tag"));
  if (o.points.empty() || o.points.size() > limits.max_points_per_object) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ".points: expected 1 to ", limits.max_points_per_object, ", got ", o.points.size()));
  }
  for (size_t i = 0; i < o.points.size(); ++i) {
    RETURN_IF_ERROR(ValidateLocation(o.points[i], absl::StrCat(field, ".points[", i, "]")));
  }
  if (o.feature.empty() || o.feature.size() > limits.max_embedding_dim) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".feature: expected 1 to ",
                                                   limits.max_embedding_dim, " values, got ",
                                                   o.feature.size()));
  }
  return ValidateEmbedding(o.feature, static_cast<uint32_t>(o.feature.size()), field + ".feature");
}

void PutMeta(rocksdb::WriteBatch& batch, RocksStorage* storage, uint32_t agent,
             const SpatialMap& map, uint32_t next_place_id, uint64_t next_object_id)
    ABSL_SHARED_LOCKS_REQUIRED(map.mutex()) {
  storage_pb::SpatialMetaRecord meta;
  meta.set_next_place_id(std::max(map.next_place_id(), next_place_id));
  meta.set_next_object_id(std::max(map.next_object_id(), next_object_id));
  batch.Put(storage->handle(Family::kSpatial), spatial_keys::Meta(agent), meta.SerializeAsString());
}

}  // namespace

SpatialStore::SpatialStore(RocksStorage* storage, const AgentRegistry* registry,
                           const EngineLimits* limits, const SpatialConfig* config,
                           const SemanticStore* semantic)
    : storage_(storage),
      registry_(registry),
      limits_(limits),
      config_(config),
      semantic_(semantic) {}

SpatialStore::~SpatialStore() = default;

std::unique_ptr<FamilyState> SpatialStore::NewAgentState(const SpatialConfig& config) {
  return std::make_unique<SpatialMap>(config.objects);
}

absl::Status SpatialStore::Load() {
  for (const std::shared_ptr<AgentState>& state : registry_->States()) {
    RETURN_IF_ERROR(LoadMap(*state));
  }
  return absl::OkStatus();
}

absl::Status SpatialStore::LoadMap(AgentState& state) {
  // The writers' lock order: the agent's mutex, then the map's.
  absl::MutexLock agent_lock(&state.mu);
  SpatialMap& map = MapOf(state);
  absl::WriterMutexLock lock(&map.mutex());
  const uint32_t agent = state.internal_id;
  uint64_t bytes = 0;
  std::map<uint32_t, PlaceMap*> by_id;
  RETURN_IF_ERROR(ForEachSpatialRecord(
      storage_, agent, spatial_keys::kPlace,
      [&](std::string_view name, const rocksdb::Slice& value) {
        map.mutex().AssertHeld();  // this loop runs under the lock taken above
        storage_pb::SpatialPlaceRecord r;
        if (!r.ParseFromArray(value.data(), static_cast<int>(value.size()))) {
          return absl::DataLossError("malformed spatial place record");
        }
        auto place = std::make_unique<PlaceMap>(r.place_id(), r.voxel_size_m(), config_->occupancy);
        by_id[r.place_id()] = place.get();
        map.AddPlace(std::string(name), std::move(place));
        bytes += keys::kAgentPrefixBytes + 1 + name.size() + value.size();
        return absl::OkStatus();
      }));
  std::map<uint32_t, std::vector<ColumnIndex>> columns;
  RETURN_IF_ERROR(ForEachSpatialRecord(
      storage_, agent, spatial_keys::kVoxels,
      [&](std::string_view key, const rocksdb::Slice& value) {
        uint32_t place_id = 0;
        BlockIndex block;
        if (!spatial_keys::ParseVoxelBlock(key, place_id, block) || !by_id.contains(place_id)) {
          return absl::DataLossError("voxel block of an unknown place");
        }
        ASSIGN_OR_RETURN(std::vector<VoxelSample> voxels,
                         DecodeVoxelBlock(std::string_view(value.data(), value.size())));
        PlaceMap& target = *by_id[place_id];
        std::vector<ColumnIndex>& pending = columns[place_id];
        target.volume.Mark(block, voxels, &pending);
        // In chunks, so that loading a large map needs no column list of all its voxels;
        // the result is the same, as later chunks re-touch the columns and neighbours.
        if (pending.size() >= kLoadColumnsPerUpdate) {
          target.occupancy.Update(target.volume, pending);
          pending.clear();
        }
        bytes += keys::kAgentPrefixBytes + 1 + key.size() + value.size();
        return absl::OkStatus();
      }));
  for (auto& [place_id, place_columns] : columns) {
    by_id[place_id]->occupancy.Update(by_id[place_id]->volume, place_columns);
  }
  RETURN_IF_ERROR(ForEachSpatialRecord(
      storage_, agent, spatial_keys::kObject,
      [&](std::string_view key, const rocksdb::Slice& value) {
        map.mutex().AssertHeld();
        storage_pb::SpatialObjectRecord r;
        if (key.size() != 8 || !r.ParseFromArray(value.data(), static_cast<int>(value.size()))) {
          return absl::DataLossError("malformed spatial object record");
        }
        map.mutable_objects().Put(FromObjectRecord(r, keys::ReadBigEndian64(key)));
        bytes += keys::kAgentPrefixBytes + 1 + key.size() + value.size();
        return absl::OkStatus();
      }));
  ASSIGN_OR_RETURN(std::optional<std::string> meta,
                   storage_->Get(Family::kSpatial, spatial_keys::Meta(agent)));
  storage_pb::SpatialMetaRecord m;
  if (meta && m.ParseFromString(*meta)) {
    map.set_next_place_id(std::max(map.next_place_id(), m.next_place_id()));
    map.set_next_object_id(std::max(map.next_object_id(), m.next_object_id()));
  }
  state.spatial_bytes = bytes;
  return absl::OkStatus();
}

absl::StatusOr<IntegrateStats> SpatialStore::IntegrateVoxels(absl::string_view agent_id,
                                                             absl::string_view place,
                                                             const perception::VoxelDelta& delta) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  RETURN_IF_ERROR(ValidateString(place, limits_->max_short_string_bytes, "place"));
  ASSIGN_OR_RETURN(std::vector<BlockDelta> blocks,
                   ValidateDelta(delta, *limits_, config_->occupancy));

  AgentState& agent = *found;
  absl::MutexLock agent_lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  SpatialMap& map = MapOf(agent);
  absl::WriterMutexLock lock(&map.mutex());

  rocksdb::WriteBatch batch;
  int64_t bytes = 0;
  PlaceMap* target = map.FindMutablePlace(place);
  std::unique_ptr<PlaceMap> created;
  if (target == nullptr) {
    created =
        std::make_unique<PlaceMap>(map.next_place_id(), delta.voxel_size_m, config_->occupancy);
    storage_pb::SpatialPlaceRecord r;
    r.set_place_id(created->place_id);
    r.set_voxel_size_m(delta.voxel_size_m);
    const std::string key =
        spatial_keys::Place(agent.internal_id, std::string_view(place.data(), place.size()));
    const std::string value = r.SerializeAsString();
    batch.Put(storage_->handle(Family::kSpatial), key, value);
    bytes += static_cast<int64_t>(key.size() + value.size());
    PutMeta(batch, storage_, agent.internal_id, map, created->place_id + 1, 0);
    target = created.get();
  } else if (target->volume.voxel_size_m() != delta.voxel_size_m) {
    return absl::InvalidArgumentError(absl::StrCat("voxel_size_m: place \"", place, "\" holds ",
                                                   target->volume.voxel_size_m(), " m voxels, got ",
                                                   delta.voxel_size_m));
  }

  IntegrateStats stats;
  for (const BlockDelta& b : blocks) {
    const std::string key = spatial_keys::VoxelBlock(agent.internal_id, target->place_id, b.block);
    std::vector<VoxelSample> stored;
    if (target->volume.HasBlock(b.block)) {
      ASSIGN_OR_RETURN(std::optional<std::string> old, storage_->Get(Family::kSpatial, key));
      if (!old) return absl::DataLossError("voxel block indexed in memory but not stored");
      ASSIGN_OR_RETURN(std::vector<VoxelSample> decoded, DecodeVoxelBlock(*old));
      stored = std::move(decoded);
      bytes -= static_cast<int64_t>(old->size());
    } else {
      bytes += static_cast<int64_t>(key.size());
    }
    stats.voxels_added += perception::MergeVoxelSamples(stored, b.voxels);
    const std::string value = EncodeVoxelBlock(stored);
    bytes += static_cast<int64_t>(value.size());
    batch.Put(storage_->handle(Family::kSpatial), key, value);
  }
  RETURN_IF_ERROR(CheckByteQuota(agent, limits_->max_bytes_per_agent, bytes, "blocks"));
  RETURN_IF_ERROR(storage_->Write(batch));

  agent.spatial_bytes = static_cast<uint64_t>(
      std::max<int64_t>(0, static_cast<int64_t>(agent.spatial_bytes) + bytes));
  if (created) {
    map.set_next_place_id(created->place_id + 1);
    map.AddPlace(std::string(place), std::move(created));
  }
  std::vector<ColumnIndex> columns;
  for (const BlockDelta& b : blocks) target->volume.Mark(b.block, b.voxels, &columns);
  stats.blocks_written = static_cast<uint32_t>(blocks.size());
  stats.cells_changed = target->occupancy.Update(target->volume, columns);
  return stats;
}

absl::StatusOr<std::vector<ObjectUpdate>> SpatialStore::ObserveObjects(
    absl::string_view agent_id, absl::string_view place, TimeMicros time,
    const std::vector<ObjectObservation>& observations) {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  RETURN_IF_ERROR(ValidateString(place, limits_->max_short_string_bytes, "place"));
  if (observations.size() > limits_->max_objects_per_batch) {
    return absl::ResourceExhaustedError(absl::StrCat("observations: ", observations.size(),
                                                     " exceed the limit of ",
                                                     limits_->max_objects_per_batch));
  }
  for (size_t i = 0; i < observations.size(); ++i) {
    RETURN_IF_ERROR(
        ValidateObservation(observations[i], *limits_, absl::StrCat("observations[", i, "]")));
  }

  AgentState& agent = *found;
  absl::MutexLock agent_lock(&agent.mu);
  if (agent.deleted) return AgentNotFound(agent_id);
  SpatialMap& map = MapOf(agent);
  absl::WriterMutexLock lock(&map.mutex());

  const std::string place_name(place);
  std::map<uint64_t, SpatialObject> staged;
  std::vector<ObjectUpdate> updates;
  uint64_t next_id = map.next_object_id();
  for (const ObjectObservation& o : observations) {
    const std::optional<uint64_t> match = map.objects().Match(place_name, o, staged);
    const SpatialObject* existing = nullptr;
    if (match) {
      auto it = staged.find(*match);
      existing = it != staged.end() ? &it->second : map.objects().Find(*match);
    }
    const uint64_t id = match ? *match : next_id++;
    SpatialObject merged = map.objects().Merge(existing, id, place_name, o, time);
    staged[id] = std::move(merged);
    updates.push_back({id, match.has_value()});
  }
  rocksdb::WriteBatch batch;
  int64_t bytes = 0;
  for (const auto& [id, object] : staged) {
    const std::string key = spatial_keys::Object(agent.internal_id, id);
    const std::string value = ToObjectRecord(object).SerializeAsString();
    if (const SpatialObject* old = map.objects().Find(id)) {
      bytes -= static_cast<int64_t>(key.size() + ToObjectRecord(*old).ByteSizeLong());
    }
    bytes += static_cast<int64_t>(key.size() + value.size());
    batch.Put(storage_->handle(Family::kSpatial), key, value);
  }
  PutMeta(batch, storage_, agent.internal_id, map, 0, next_id);
  RETURN_IF_ERROR(CheckByteQuota(agent, limits_->max_bytes_per_agent, bytes, "observations"));
  RETURN_IF_ERROR(storage_->Write(batch));
  agent.spatial_bytes = static_cast<uint64_t>(
      std::max<int64_t>(0, static_cast<int64_t>(agent.spatial_bytes) + bytes));
  map.set_next_object_id(next_id);
  for (auto& [id, object] : staged) map.mutable_objects().Put(std::move(object));
  return updates;
}

}  // namespace ella::engine
