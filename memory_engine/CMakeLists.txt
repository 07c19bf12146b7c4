add_library(ella_memory_engine
  src/core/access_tokens.cc
  src/core/agent_registry.cc
  src/core/key_codec.cc
  src/core/record_codec.cc
  src/core/rocks_storage.cc
  src/core/text_embedder.cc
  src/core/validation.cc
  src/index/code_kernels.cc
  src/index/search_pool.cc
  src/index/vector_code.cc
  src/episodic/approximate_search.cc
  src/episodic/candidate_set.cc
  src/episodic/episodic_store.cc
  src/episodic/event_index.cc
  src/episodic/event_reader.cc
  src/episodic/exact_search.cc
  src/episodic/reference_scorer.cc
  src/episodic/relevance_clusters.cc
  src/semantic/item_text.cc
  src/semantic/knowledge_search.cc
  src/semantic/name_key.cc
  src/semantic/seed_import.cc
  src/semantic/semantic_codec.cc
  src/semantic/semantic_graph.cc
  src/semantic/semantic_store.cc
  src/semantic/semantic_store_queries.cc
  src/semantic/semantic_support.cc
  src/semantic/semantic_writer.cc
  src/spatial/object_layer.cc
  src/spatial/occupancy_grid.cc
  src/spatial/occupancy_render.cc
  src/spatial/path_planner.cc
  src/spatial/region_layer.cc
  src/spatial/spatial_codec.cc
  src/spatial/spatial_store.cc
  src/spatial/spatial_store_queries.cc
  src/spatial/volume_grid.cc
  src/context.cc
  src/engine.cc)
add_library(ella::memory_engine ALIAS ella_memory_engine)
target_include_directories(ella_memory_engine
  PUBLIC include
  PRIVATE src)
# No implicit fused multiply-adds: the exact search must reproduce the reference scorer's
# arithmetic bit for bit, whatever instructions a function is compiled for. No errno from sqrt
# (same results, but the loops over candidates can vectorise).
target_compile_options(ella_memory_engine PRIVATE ${ELLA_WARNINGS} -ffp-contract=off -fno-math-errno)
target_link_libraries(ella_memory_engine
  PUBLIC absl::status absl::statusor absl::strings ella::perception
  PRIVATE ella_storage_proto RocksDB::rocksdb-shared OpenCVLite::OpenCVLite Threads::Threads
    OpenSSL::Crypto nlohmann_json::nlohmann_json)

# Tests reach the internals (key codec, storage) through this interface target.
add_library(ella_memory_engine_internal INTERFACE)
target_include_directories(ella_memory_engine_internal INTERFACE src)
target_link_libraries(ella_memory_engine_internal INTERFACE
  ella_memory_engine ella_storage_proto RocksDB::rocksdb-shared)
