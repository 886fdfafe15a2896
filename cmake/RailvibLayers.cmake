# The layering, read from cmake/layers.txt (docs/architecture.md): one line per layer,
# `<layer>: <the layers directly below it>`, bottom first. It sets the links of each
# railvib_<layer> (railvib_add_layer), of the executable railvib and of the Python module
# (railvib_layer_links), and scripts/check_layers.py (the ctest test layering/includes)
# checks every #include against the same lines.
set(RAILVIB_LAYERS_FILE ${PROJECT_SOURCE_DIR}/cmake/layers.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RAILVIB_LAYERS_FILE})
# Layers that are programs, not libraries (no target railvib_<layer>): a layer above one
# links what the program links.
set(RAILVIB_PROGRAM_LAYERS cli python)
set(RAILVIB_LAYERS "")
file(STRINGS ${RAILVIB_LAYERS_FILE} railvib_layer_lines)
foreach(line IN LISTS railvib_layer_lines)
  string(REGEX REPLACE "#.*$" "" line "${line}")
  string(STRIP "${line}" line)
  if(line STREQUAL "")
    continue()
  endif()
  if(NOT line MATCHES "^([a-z][a-z0-9_]*):(.*)$")
    message(FATAL_ERROR "${RAILVIB_LAYERS_FILE}: expected '<layer>: <layers below>', got '${line}'")
  endif()
  set(name ${CMAKE_MATCH_1})
  string(STRIP "${CMAKE_MATCH_2}" below)
  string(REGEX REPLACE "[ \t]+" ";" below "${below}")
  foreach(d IN LISTS below)
    if(NOT d IN_LIST RAILVIB_LAYERS)
      message(FATAL_ERROR "${RAILVIB_LAYERS_FILE}: layer '${name}' uses '${d}', which is not listed above it")
    endif()
  endforeach()
  set(RAILVIB_LAYER_DEPS_${name} ${below})
  list(APPEND RAILVIB_LAYERS ${name})
endforeach()

# railvib_layer_links(<layer> <out-var>): the targets <layer> links, from layers.txt.
function(railvib_layer_links name out)
  if(NOT name IN_LIST RAILVIB_LAYERS)
    message(FATAL_ERROR "'${name}' is not a layer of ${RAILVIB_LAYERS_FILE}")
  endif()
  set(links "")
  foreach(d IN LISTS RAILVIB_LAYER_DEPS_${name})
    if(d IN_LIST RAILVIB_PROGRAM_LAYERS)
      railvib_layer_links(${d} sub)
      list(APPEND links ${sub})
    else()
      list(APPEND links railvib_${d})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES links)
  set(${out} ${links} PARENT_SCOPE)
endfunction()

# railvib_add_layer(<name> [DIRS <src subfolders>] [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Builds the static library railvib_<name> from src/<dir>/*.cpp (DIRS: <name>; globbed,
# so a new file pair needs no CMake edit), linking the layers below it as layers.txt
# lists them plus the third-party PUBLIC_DEPS / PRIVATE_DEPS. A layer without sources
# (header-only) is an INTERFACE target.
set(RAILVIB_LAYER_TARGETS "")
function(railvib_add_layer name)
  cmake_parse_arguments(L "" "" "DIRS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT L_DIRS)
    set(L_DIRS ${name})
  endif()
  railvib_layer_links(${name} layer_links)
  set(sources "")
  foreach(d IN LISTS L_DIRS)
    file(GLOB s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${d}/*.cpp)
    list(APPEND sources ${s})
  endforeach()
  set(t railvib_${name})
  if(sources)
    add_library(${t} STATIC ${sources})
    target_include_directories(${t} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${t} PUBLIC ${layer_links} ${L_PUBLIC_DEPS})
    if(L_PRIVATE_DEPS)
      # Static libraries carry private deps in their link interface anyway;
      # keep them out of the exported usage requirements' include paths.
      target_link_libraries(${t} PRIVATE ${L_PRIVATE_DEPS})
    endif()
    target_compile_options(${t} PRIVATE -Wall -Wextra -Wpedantic)
  else()
    add_library(${t} INTERFACE)
    target_include_directories(${t} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${t} INTERFACE ${layer_links} ${L_PUBLIC_DEPS} ${L_PRIVATE_DEPS})
  endif()
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${name})
  add_library(railvib::${name} ALIAS ${t})
  set(RAILVIB_LAYER_TARGETS ${RAILVIB_LAYER_TARGETS} ${t} PARENT_SCOPE)
endfunction()

# railvib_check_layers_defined(): every library layer of layers.txt has its target.
function(railvib_check_layers_defined)
  foreach(l IN LISTS RAILVIB_LAYERS)
    if(NOT l IN_LIST RAILVIB_PROGRAM_LAYERS AND NOT TARGET railvib_${l})
      message(FATAL_ERROR "layer '${l}' of ${RAILVIB_LAYERS_FILE} has no target railvib_${l} (railvib_add_layer)")
    endif()
  endforeach()
endfunction()
