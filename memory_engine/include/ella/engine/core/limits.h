#pragma once

#include <cstddef>
#include <cstdint>

namespace ella::engine {

/// Sizes the engine accepts. Requests beyond them fail with RESOURCE_EXHAUSTED naming the field
/// (or INVALID_ARGUMENT for malformed values), so a single client cannot make the shared server
/// allocate or store without bound.
struct EngineLimits {
  size_t max_agent_id_bytes = 128;               ///< DESIGN section 7
  size_t max_events_per_batch = 1000;            ///< events per AddEvents, ids per DeleteEvents
  uint32_t max_top_k = 1000;                     ///< results per Retrieve
  size_t max_image_bytes = 8u << 20;             ///< encoded image size
  uint64_t max_image_pixels = 16u << 20;         ///< decoded width x height (decompression bombs)
  uint32_t max_embedding_dim = 8192;             ///< values per embedding vector
  size_t max_text_bytes = 64u << 10;             ///< description, query text, display name
  size_t max_short_string_bytes = 1024;          ///< place, kind, each name, model names
  size_t max_list_entries = 256;                 ///< names, attributes, profile, filter lists
  size_t max_attribute_value_bytes = 16u << 10;  ///< attribute and profile values
  uint64_t max_events_per_agent = 0;             ///< live events an agent may hold; 0: no quota
  size_t max_knowledge_per_batch = 1000;         ///< nodes or items per semantic write
  size_t max_seed_bytes = 4u << 20;              ///< seed knowledge JSON document
  uint32_t max_hops = 8;                         ///< Neighbors search depth
  uint32_t max_neighbor_nodes = 10000;           ///< nodes one Neighbors answer may hold
  uint32_t max_page_size = 1000;                 ///< nodes per ListNodes page
  size_t max_voxel_blocks_per_batch = 16384;     ///< blocks per IntegrateVoxels (a frame: ~2-4k)
  size_t max_objects_per_batch = 256;            ///< observations per ObserveObjects
  size_t max_points_per_object = 16384;          ///< points of one object observation
  size_t max_path_points = 100000;               ///< points of a previous path
  uint32_t max_map_side = 4096;                  ///< cells per side of an occupancy answer
  /// Bytes an agent may store (records, last-access times, vectors, images, knowledge, voxels,
  /// objects); 0: no quota.
  uint64_t max_bytes_per_agent = 0;
};

}  // namespace ella::engine
