# An out-of-tree Fountain plugin: it needs nothing of the Fountain source
# tree, only the installed SDK (headers + CMake package).
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/fountain/install
#   cmake --build build
#   fountain-engine --plugins build scene.yaml
cmake_minimum_required(VERSION 3.20)
project(fountain_example_drip VERSION 1.0.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Provides the target fountain::sdk (include path, C++20) and the function
# fountain_add_plugin().
find_package(Fountain 0.1 REQUIRED)

# A MODULE library `drip.so` (no lib prefix), hidden visibility: only
# `fountain_plugin_entry` is exported. Links fountain::sdk.
fountain_add_plugin(drip SOURCES drip.cpp)
target_compile_options(drip PRIVATE -Wall -Wextra)
