cmake_minimum_required(VERSION 3.24)
project(Fountain VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FOUNTAIN_WITH_OPENVDB "Surface spray with OpenVDB" ON)
option(FOUNTAIN_WITH_PREVIEW "Offscreen preview frames with OSMesa" ON)
option(FOUNTAIN_WITH_PYTHON "Build the pybind11 module" ON)
option(FOUNTAIN_BUILD_TESTS "Build the tests" ON)
# OFF builds only the SDK, the geometry library and the plugins (for
# working on one plugin while the host changes).
option(FOUNTAIN_BUILD_ENGINE "Build the host library, tools and bindings" ON)
option(FOUNTAIN_BUILD_BENCH "Build the benchmarks" ON)
set(FOUNTAIN_PLUGINS "surface;spray;wave" CACHE STRING "Built-in plugins to build")
# The hot loops have x86 variants (SSE2 intrinsics, AVX2/AVX-512 clones
# chosen at run time) and portable ones, which other CPUs get. ON builds
# the portable ones on x86 too, so CI can check they give the same bits.
option(FOUNTAIN_PORTABLE_KERNELS "Use only the portable kernels, also on x86" OFF)
if(FOUNTAIN_PORTABLE_KERNELS)
  add_compile_definitions(FOUNTAIN_PORTABLE_KERNELS=1)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)

# Where the built-in plugins land, in the build tree and installed; the
# engine looks in both, so they are found without --plugins.
set(FOUNTAIN_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/fountain/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(FOUNTAIN_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/fountain/plugins)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(assimp REQUIRED)
find_package(PNG REQUIRED)
# Double precision Bullet: pkg-config sets BT_USE_DOUBLE_PRECISION to match.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

include(FountainPlugin)

if(FOUNTAIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(core)
foreach(plugin IN LISTS FOUNTAIN_PLUGINS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/${plugin}/CMakeLists.txt)
    add_subdirectory(plugins/${plugin})
  endif()
endforeach()
add_subdirectory(tools)
if(FOUNTAIN_BUILD_ENGINE AND FOUNTAIN_WITH_PYTHON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/python/CMakeLists.txt)
  add_subdirectory(bindings/python)
endif()
if(FOUNTAIN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FOUNTAIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The SDK: headers, the CMake package and fountain_add_plugin().
include(CMakePackageConfigHelpers)
install(DIRECTORY core/include/fountain DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Exported as fountain::sdk (the target's own name would give fountain::fountain_sdk).
set_target_properties(fountain_sdk PROPERTIES EXPORT_NAME sdk)
install(TARGETS fountain_sdk EXPORT FountainTargets)
install(EXPORT FountainTargets NAMESPACE fountain:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fountain)
configure_package_config_file(cmake/FountainConfig.cmake.in
  ${CMAKE_BINARY_DIR}/FountainConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fountain)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/FountainConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/FountainConfig.cmake ${CMAKE_BINARY_DIR}/FountainConfigVersion.cmake
  cmake/FountainPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fountain)
