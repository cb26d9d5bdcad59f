find_package(CLI11 REQUIRED)
# Cairo (Debian: libcairo2-dev) draws the pictures of `pdm diagram`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf cairo-png)
# Scenes and reports (JSON) and user expressions of x, y, z (`pdm fluid`).
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
# The pdm command-line tool: one source file per subcommand in examples/pdm/.
file(GLOB pdm_tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pdm/*.cpp)
add_executable(pdm_tool ${pdm_tool_sources})
set_target_properties(pdm_tool PROPERTIES OUTPUT_NAME pdm)
target_link_libraries(pdm_tool PRIVATE pdm::instances pdm_warnings CLI11::CLI11 PkgConfig::CAIRO
                      pdm::masonry nlohmann_json::nlohmann_json PkgConfig::MUPARSER)
install(TARGETS pdm_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Programs a user copies (examples/<name>/: main.cpp and a CMakeLists.txt that
# also builds on its own against an installed pdm). tests/CMakeLists.txt runs them.
set(PDM_EXAMPLES power_diagram capacity_on_a_surface your_own_density your_own_complex
    fluid_from_cpp metric_round_trip masonry_form_finding)
foreach(example ${PDM_EXAMPLES})
  add_subdirectory(${example})
  target_link_libraries(${example} PRIVATE pdm_warnings)
endforeach()
set(PDM_EXAMPLES ${PDM_EXAMPLES} PARENT_SCOPE)

# Procedural masonry shapes (examples/masonry/).
add_executable(example_masonry_shapes masonry/masonry_shapes.cpp)
target_link_libraries(example_masonry_shapes PRIVATE pdm::pdm pdm_warnings)
