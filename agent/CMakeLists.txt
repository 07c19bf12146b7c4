# The Ella agent (ella::agent): one character per process, a client of the simulator and of the
# memory server (see README.md).

# The prompt templates are compiled in, so that the binary needs no source tree.
file(GLOB ELLA_PROMPT_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prompts/*.txt)
set(ELLA_PROMPT_ENTRIES "")
foreach(file ${ELLA_PROMPT_FILES})
  get_filename_component(name ${file} NAME_WE)
  file(READ ${file} text)
  string(APPEND ELLA_PROMPT_ENTRIES "      {\"${name}\", R\"ELLA_PROMPT(${text})ELLA_PROMPT\"},\n")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ELLA_PROMPT_FILES})
configure_file(src/backbones/prompt_texts.cc.in ${CMAKE_CURRENT_BINARY_DIR}/prompt_texts.cc @ONLY)

add_library(ella_agent
  src/agent.cc
  src/agent_social.cc
  src/backbones/answer_parsing.cc
  src/backbones/openai_chat.cc
  src/backbones/prompt_render.cc
  src/backbones/rules.cc
  src/backbones/rules_errands.cc
  src/backbones/rules_phrases.cc
  src/day_plan.cc
  src/memory_port.cc
  src/memory_views.cc
  src/memory_writer.cc
  src/navigator.cc
  src/perception_step.cc
  src/recall.cc
  src/seed.cc
  src/sim_link.cc
  ${CMAKE_CURRENT_BINARY_DIR}/prompt_texts.cc)
add_library(ella::agent ALIAS ella_agent)
# httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers in a shared unity batch.
set_source_files_properties(src/backbones/openai_chat.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(ella_agent PUBLIC include PRIVATE src)
target_compile_options(ella_agent PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_agent
  PUBLIC absl::status absl::statusor absl::strings absl::time ella::base ella::perception
    ella::sim_proto ella::proto ella::client
  PRIVATE PkgConfig::CppHttplib nlohmann_json::nlohmann_json spdlog::spdlog
    OpenCVLite::OpenCVLite)

# Tests reach the internals (prompt rendering, answer parsing) through this interface target.
add_library(ella_agent_internal INTERFACE)
target_include_directories(ella_agent_internal INTERFACE src)
target_link_libraries(ella_agent_internal INTERFACE ella_agent nlohmann_json::nlohmann_json)
