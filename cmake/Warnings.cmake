# One interface target carries the project's warning and sanitizer flags; every
# target links it so the policy lives here only.
add_library(tidepile_flags INTERFACE)
target_compile_options(tidepile_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(TIDEPILE_WERROR)
  target_compile_options(tidepile_flags INTERFACE -Werror)
endif()
# No build-id note: it is a digest of the whole file, version text included, so every commit would
# change every executable's bytes and with them its code identity (core/version.hpp), the cache key.
target_link_options(tidepile_flags INTERFACE -Wl,--build-id=none)
if(TIDEPILE_NATIVE)
  target_compile_options(tidepile_flags INTERFACE -march=native)
endif()
if(TIDEPILE_SANITIZE)
  target_compile_options(tidepile_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(tidepile_flags INTERFACE -fsanitize=address,undefined)
endif()

# tidepile_add_library(name SOURCES... DEPS...): libs/<name> with public headers
# under libs/<name>/include/tidepile/<name>/.
function(tidepile_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(tidepile_${name} ${ARG_SOURCES})
  add_library(tidepile::${name} ALIAS tidepile_${name})
  target_include_directories(tidepile_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(tidepile_${name} PUBLIC ${ARG_DEPS} PRIVATE tidepile_flags)
  set_property(GLOBAL APPEND PROPERTY TIDEPILE_LIBRARIES ${name})
endfunction()

# tidepile_add_app(stage SOURCES... DEPS...): builds the executable tidepile-<stage>.
function(tidepile_add_app stage)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(tidepile-${stage} ${ARG_SOURCES})
  target_link_libraries(tidepile-${stage} PRIVATE ${ARG_DEPS} tidepile_flags)
  install(TARGETS tidepile-${stage} RUNTIME DESTINATION bin)
  set_property(GLOBAL APPEND PROPERTY TIDEPILE_STAGE_TARGETS tidepile-${stage})
endfunction()

# tidepile_stage_schemas(stage [ARTIFACT]): the stage's JSON schemas in schemas/ are generated
# from its declarations; a test fails when the committed files drift from them, and the target
# update-schemas rewrites them.
if(NOT TARGET update-schemas)
  add_custom_target(update-schemas)
endif()
function(tidepile_stage_schemas stage)
  cmake_parse_arguments(ARG "ARTIFACT" "" "" ${ARGN})
  set(kinds params)
  if(ARG_ARTIFACT)
    list(APPEND kinds artifact)
  endif()
  set(commands "")
  foreach(kind IN LISTS kinds)
    if(kind STREQUAL params)
      set(file ${CMAKE_SOURCE_DIR}/schemas/params/tidepile-${stage}.json)
    else()
      set(file ${CMAKE_SOURCE_DIR}/schemas/artifacts/${stage}.json)
    endif()
    list(APPEND commands COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:tidepile-${stage}> -DKIND=${kind}
         -DFILE=${file} -DUPDATE=ON -P ${CMAKE_SOURCE_DIR}/cmake/CheckSchema.cmake)
    if(TIDEPILE_BUILD_TESTS)
      add_test(NAME schema-drift.${stage}.${kind}
        COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:tidepile-${stage}> -DKIND=${kind} -DFILE=${file}
                -P ${CMAKE_SOURCE_DIR}/cmake/CheckSchema.cmake)
      set_tests_properties(schema-drift.${stage}.${kind} PROPERTIES LABELS unit)
    endif()
  endforeach()
  add_custom_target(update-schemas-${stage} ${commands} DEPENDS tidepile-${stage} VERBATIM)
  add_dependencies(update-schemas update-schemas-${stage})
endfunction()
