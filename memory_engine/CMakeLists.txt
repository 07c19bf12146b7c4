add_library(ella_memory_engine
  src/access_tokens.cc
  src/agent_registry.cc
  src/approximate_search.cc
  src/candidate_set.cc
  src/code_kernels.cc
  src/context.cc
  src/engine.cc
  src/episodic_store.cc
  src/event_index.cc
  src/event_reader.cc
  src/exact_search.cc
  src/item_text.cc
  src/key_codec.cc
  src/knowledge_search.cc
  src/name_key.cc
  src/object_layer.cc
  src/occupancy_grid.cc
  src/occupancy_render.cc
  src/path_planner.cc
  src/record_codec.cc
  src/reference_scorer.cc
  src/region_layer.cc
  src/relevance_clusters.cc
  src/rocks_storage.cc
  src/seed_import.cc
  src/semantic_codec.cc
  src/semantic_graph.cc
  src/semantic_queries.cc
  src/semantic_store.cc
  src/semantic_support.cc
  src/semantic_writer.cc
  src/search_pool.cc
  src/spatial_codec.cc
  src/spatial_queries.cc
  src/spatial_store.cc
  src/text_embedder.cc
  src/validation.cc
  src/vector_code.cc
  src/volume_grid.cc)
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
