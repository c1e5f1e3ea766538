cmake_minimum_required(VERSION 3.22)
project(gendp VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the runtime's timing targets only mean something optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GENDP_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(GENDP_SANITIZE "Build kernels, core and unit tests with ASan + UBSan" OFF)
option(GENDP_WITH_TORCH "Build the libtorch training library and parity tests" ON)
option(GENDP_WITH_BULLET "Build the Bullet digital twin" ON)
option(GENDP_BENCH "Build the Google Benchmark binaries" ON)

# ccache (a Debian package installed by `make setup`) makes rebuilds and clean-clone CI cheap.
find_program(GENDP_CCACHE ccache)
if(GENDP_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GENDP_CCACHE})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# No implicit FMA contraction: the scalar reference and SIMD paths then round the same way
# and most kernels can be compared bit for bit (explicit xsimd::fma is still used where a
# kernel wants it, e.g. GEMM).
add_compile_options(-ffp-contract=off)
if(GENDP_NATIVE)
  add_compile_options(-march=native)
endif()
if(GENDP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  # The sanitizer build checks the runtime layers; the heavy edges are built normally.
  set(GENDP_WITH_TORCH OFF)
  set(GENDP_WITH_BULLET OFF)
  set(GENDP_BENCH OFF)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(xsimd REQUIRED)
# Debian's xsimd config drags in an xtl link that is not needed; use its headers only.
get_target_property(GENDP_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)

# One library per folder. core and kernels link nothing but Eigen/xsimd (and urdfdom).
file(GLOB GENDP_KERNEL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cpp)
add_library(gendp_kernels STATIC ${GENDP_KERNEL_SOURCES})
target_include_directories(gendp_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gendp_kernels PUBLIC Eigen3::Eigen)
target_include_directories(gendp_kernels SYSTEM PUBLIC ${GENDP_XSIMD_INCLUDE})

file(GLOB GENDP_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/*.cpp)
add_library(gendp_core STATIC ${GENDP_CORE_SOURCES})
target_link_libraries(gendp_core PUBLIC gendp_kernels)
# The robot model reads URDF through urdfdom (the one outside parser core may use).
target_include_directories(gendp_core SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
target_link_libraries(gendp_core PUBLIC ${urdfdom_LIBRARIES})

file(GLOB GENDP_PLATFORM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/platform/*.cpp)
add_library(gendp_platform STATIC ${GENDP_PLATFORM_SOURCES} ${PROJECT_SOURCE_DIR}/platform/README.md)
# platform reads and writes the outside world's files: YAML configs, HDF5 episodes, images.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui videoio)
target_link_libraries(gendp_platform PUBLIC gendp_core Threads::Threads yaml-cpp
                      nlohmann_json::nlohmann_json ${HDF5_CXX_LIBRARIES} ${OpenCV_LIBS})
target_include_directories(gendp_platform SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(gendp_platform PUBLIC ${HDF5_CXX_DEFINITIONS})
set_target_properties(gendp_platform PROPERTIES LINKER_LANGUAGE CXX)

if(GENDP_WITH_BULLET)
  find_package(Bullet REQUIRED)
  file(GLOB GENDP_SIM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim_bullet/*.cpp)
  add_library(gendp_sim_bullet STATIC ${GENDP_SIM_SOURCES} ${PROJECT_SOURCE_DIR}/sim_bullet/README.md)
  target_include_directories(gendp_sim_bullet SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
  target_link_libraries(gendp_sim_bullet PUBLIC gendp_platform ${BULLET_LIBRARIES})
  set_target_properties(gendp_sim_bullet PROPERTIES LINKER_LANGUAGE CXX)
endif()

if(GENDP_WITH_TORCH)
  find_package(Torch REQUIRED CONFIG)
  file(GLOB GENDP_TRAIN_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/train/*.cpp)
  add_library(gendp_train STATIC ${GENDP_TRAIN_SOURCES} ${PROJECT_SOURCE_DIR}/train/README.md)
  target_link_libraries(gendp_train PUBLIC gendp_platform ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
  set_target_properties(gendp_train PROPERTIES LINKER_LANGUAGE CXX)
  # libtorch's headers are not -Wpedantic clean; keep our own warnings meaningful.
  target_include_directories(gendp_train SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
endif()

add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
