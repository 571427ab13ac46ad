# fountain_add_plugin(NAME SOURCES... [LINK targets...] [NO_INSTALL])
# A Fountain plugin: a MODULE library named NAME.so (no lib prefix), hidden
# visibility so only the entry symbol `fountain_plugin_entry` is exported.
function(fountain_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "" "SOURCES;LINK" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES} ${ARG_UNPARSED_ARGUMENTS})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(TARGET fountain::sdk)
    target_link_libraries(${name} PRIVATE fountain::sdk)
  else()
    target_link_libraries(${name} PRIVATE fountain_sdk)
  endif()
  if(ARG_LINK)
    target_link_libraries(${name} PRIVATE ${ARG_LINK})
  endif()
  if(NOT APPLE)
    # Export the entry symbol and nothing else (template instantiations of
    # the standard library would otherwise leak out as weak symbols).
    set(map ${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
    file(WRITE ${map} "{ global: fountain_plugin_entry; local: *; };\n")
    target_link_options(${name} PRIVATE -Wl,--no-undefined -Wl,--version-script=${map})
    set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${map})
  endif()
  # Inside Fountain's own tree: next to the engine, and installed with it.
  if(DEFINED FOUNTAIN_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FOUNTAIN_PLUGIN_OUTPUT_DIR})
    if(NOT ARG_NO_INSTALL)
      install(TARGETS ${name} LIBRARY DESTINATION ${FOUNTAIN_PLUGIN_INSTALL_DIR})
    endif()
  endif()
endfunction()
