find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of kernels, core and platform: one binary, each TEST registered with ctest.
# It carries the allocation counter, which replaces the process's allocation functions.
file(GLOB UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(unit_tests ${UNIT_TEST_SOURCES} support/alloc_counter.cpp)
target_link_libraries(unit_tests PRIVATE gendp_platform GTest::gtest_main)
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)

if(GENDP_WITH_TORCH)
  # The C++ kernels and runtime against libtorch on the same inputs and weights.
  file(GLOB TORCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/torch/*_test.cpp)
  if(TORCH_TEST_SOURCES)
    add_executable(torch_tests ${TORCH_TEST_SOURCES})
    target_link_libraries(torch_tests PRIVATE gendp_train GTest::gtest_main)
    gtest_discover_tests(torch_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS torch)
  endif()
endif()

if(GENDP_WITH_BULLET)
  file(GLOB SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*_test.cpp)
  if(SIM_TEST_SOURCES)
    add_executable(sim_tests ${SIM_TEST_SOURCES})
    target_link_libraries(sim_tests PRIVATE gendp_sim_bullet GTest::gtest_main)
    gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS sim)
  endif()
endif()

if(GENDP_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE gendp_core benchmark::benchmark)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
endif()

# Callgrind timing programs (make timing-check): tests/timing/*_timing.cpp, one binary each.
file(GLOB TIMING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/timing/*_timing.cpp)
foreach(src ${TIMING_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gendp_platform)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/timing)
endforeach()
