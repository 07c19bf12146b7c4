# Checks who includes what inside the engine (memory_engine/README.md, "Who may include what"):
# a layer sees its own headers, the layers below it and the public headers of the families it
# uses, never another family's internals. Run as `cmake -DENGINE_DIR=... -P include_rules.cmake`.
if(NOT ENGINE_DIR)
  message(FATAL_ERROR "pass -DENGINE_DIR=<memory_engine folder>")
endif()

# Engine-internal and public prefixes each layer may include, besides system and other
# modules' headers (absl/, rocksdb/, ella/perception/, ...).
set(allowed_core "core/;ella/engine/core/")
set(allowed_index "index/;ella/engine/index/")
set(allowed_episodic "core/;index/;episodic/;ella/engine/core/;ella/engine/episodic/")
set(allowed_semantic
  "core/;index/;semantic/;ella/engine/core/;ella/engine/semantic/;ella/engine/episodic/")
set(allowed_spatial
  "core/;index/;spatial/;ella/engine/core/;ella/engine/spatial/;ella/engine/semantic/")
set(engine_prefixes "core/;index/;episodic/;semantic/;spatial/;ella/engine/")

# Sets `out` to TRUE when `text` begins with one of `prefixes`.
function(starts_with_any text prefixes out)
  set(found FALSE)
  foreach(prefix ${prefixes})
    string(FIND "${text}" "${prefix}" at)
    if(at EQUAL 0)
      set(found TRUE)
    endif()
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

set(violations "")
set(checked 0)
foreach(layer core index episodic semantic spatial)
  file(GLOB files "${ENGINE_DIR}/src/${layer}/*" "${ENGINE_DIR}/include/ella/engine/${layer}/*")
  foreach(path ${files})
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${path}" lines REGEX "^#include \"")
    foreach(line ${lines})
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
      starts_with_any("${header}" "${engine_prefixes}" in_engine)
      starts_with_any("${header}" "${allowed_${layer}}" allowed)
      if(in_engine AND NOT allowed)
        file(RELATIVE_PATH relative "${ENGINE_DIR}" "${path}")
        list(APPEND violations "${relative} (layer ${layer}) includes \"${header}\"")
      endif()
    endforeach()
  endforeach()
endforeach()

if(checked LESS 50)
  message(FATAL_ERROR "only ${checked} engine files found under ${ENGINE_DIR}: wrong folder?")
endif()
if(violations)
  list(JOIN violations "\n  " listed)
  message(FATAL_ERROR "engine include rules broken:\n  ${listed}")
endif()
message(STATUS "engine include rules hold in ${checked} files")
