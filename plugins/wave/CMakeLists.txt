# The wave heightfield: the solver and module as a static PIC library (the
# tests link it directly), wrapped by the plugin that exports the entry.
add_library(fountain_wave_impl STATIC
  src/region.cpp
  src/footprint.cpp
  src/solver.cpp
  src/column_sweep.cpp
  src/solver_measures.cpp
  src/solver_wetdry.cpp
  src/pool_params.cpp
  src/pool_module.cpp
  src/pool_impact.cpp
  src/spill.cpp)
target_include_directories(fountain_wave_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fountain_wave_impl PUBLIC fountain_sdk TBB::tbb)
set_target_properties(fountain_wave_impl PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# The solver's line loops select wet/dry face coefficients without branches;
# GCC and Clang if-convert (and so vectorise) them only when they may assume
# no floating-point traps. Values are unchanged (no reassociation, no
# contraction); only the sweeps' two TUs get it.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/solver.cpp src/column_sweep.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off;-Wno-psabi")
  # The volume's compensated sum must not be contracted either.
  set_source_files_properties(src/solver_measures.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
  # The wet/dry limit's volume moves as it did inside solver.cpp.
  set_source_files_properties(src/solver_wetdry.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()

fountain_add_plugin(fountain_wave SOURCES src/entry.cpp LINK fountain_wave_impl)
