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
    add_executable(torch_tests ${TORCH_TEST_SOURCES} support/alloc_counter.cpp)
    target_link_libraries(torch_tests PRIVATE gendp_train GTest::gtest_main)
    gtest_discover_tests(torch_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS torch)
  endif()
endif()

if(GENDP_WITH_BULLET)
  file(GLOB SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*_test.cpp)
  if(SIM_TEST_SOURCES)
    add_executable(sim_tests ${SIM_TEST_SOURCES} support/alloc_counter.cpp)
    target_link_libraries(sim_tests PRIVATE gendp_sim_bullet GTest::gtest_main)
    gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS sim)
  endif()
endif()

# The commands' shared support (tools/support/): task configs, policy bundles.
file(GLOB TOOLS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*_test.cpp)
if(TOOLS_TEST_SOURCES)
  add_executable(tools_tests ${TOOLS_TEST_SOURCES})
  target_link_libraries(tools_tests PRIVATE gendp_tool_support GTest::gtest_main)
  gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS tools)
endif()

# Cyclone DDS (platform/dds): validation, the bridge, loopback nodes; every test that opens
# DDS uses its own domain id.
file(GLOB DDS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*_test.cpp)
if(DDS_TEST_SOURCES)
  add_executable(dds_tests ${DDS_TEST_SOURCES})
  target_link_libraries(dds_tests PRIVATE gendp_dds GTest::gtest_main)
  if(GENDP_WITH_BULLET)  # twin-driven tests: recording, deploy as its own process
    target_link_libraries(dds_tests PRIVATE gendp_dds_twin gendp_tool_support)
    target_compile_definitions(dds_tests PRIVATE GENDP_DDS_TESTS_TWIN=1
                                                 GENDP_BIN="$<TARGET_FILE:gendp>")
    add_dependencies(dds_tests gendp)
  endif()
  if(GENDP_WITH_TORCH)  # the recorded file through the training loader
    target_link_libraries(dds_tests PRIVATE gendp_train)
    target_compile_definitions(dds_tests PRIVATE GENDP_DDS_TESTS_TRAIN=1)
  endif()
  gtest_discover_tests(dds_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS dds)
endif()

if(GENDP_BENCH)
  find_package(benchmark REQUIRED)
  # Runtime benches link platform (for the thread pool); tests/bench/sim/ ones the twin.
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  set(SIM_BENCH_SOURCES "")
  if(GENDP_WITH_BULLET)
    file(GLOB SIM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/sim/*_bench.cpp)
  endif()
  foreach(src ${BENCH_SOURCES} ${SIM_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    if(src IN_LIST SIM_BENCH_SOURCES)
      target_link_libraries(${name} PRIVATE gendp_sim_bullet benchmark::benchmark)
    else()
      target_link_libraries(${name} PRIVATE gendp_platform benchmark::benchmark)
    endif()
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
  if(TARGET dds_latency_bench)  # DDS loopback latency: the policy node and its transport
    target_link_libraries(dds_latency_bench PRIVATE gendp_dds)
  endif()
  # tests/bench/train/: training throughput with the commands' own task-config setup.
  if(GENDP_WITH_TORCH AND GENDP_WITH_BULLET)
    file(GLOB TRAIN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/train/*_bench.cpp)
    foreach(src ${TRAIN_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE gendp_train gendp_tool_support benchmark::benchmark)
      set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
    endforeach()
  endif()
endif()

# Callgrind timing programs (make timing-check): tests/timing/*_timing.cpp, one binary each.
file(GLOB TIMING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/timing/*_timing.cpp)
foreach(src ${TIMING_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gendp_platform)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/timing)
endforeach()
