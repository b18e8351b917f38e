# gliderguide firmware. The host build (SIL executable, unit tests) and the Cortex-M4F cross
# build (cmake -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake) share the core file list.
cmake_minimum_required(VERSION 3.20)
project(gliderguide_firmware LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
set(CMAKE_C_FLAGS_RELEASE "-O2")

find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 /usr/local/include/eigen3 REQUIRED)

set(GG_CORE_SOURCES
  core/polar_table.cpp core/moving_mass.cpp core/singular_arc.cpp core/flight_model.cpp core/alpha_hold.cpp
  core/flight_estimator.cpp core/polar_fit.cpp core/pullup.cpp core/pitch_reference.cpp core/fault_monitor.cpp core/mission.cpp
  core/navigation.cpp core/guidance_loop.cpp)
# The polar fit runs a few times a mission, an iteration a step: size before speed (flash is the M4F's
# tightest budget; its worst step is measured by make bench).
set_source_files_properties(core/polar_fit.cpp PROPERTIES COMPILE_OPTIONS -Os)
set(GG_BUS_SOURCES bus/frames.cpp bus/crc8.cpp bus/crc16.cpp bus/mission_upload.cpp bus/slcan.cpp generated/glider.c)

# Embedded rules for everything that flies: no exceptions, no RTTI, Eigen never allocates.
set(GG_EMBEDDED_FLAGS -fno-exceptions -fno-rtti -Wall -Wextra -Wconversion -Wshadow -Werror
    -ffunction-sections -fdata-sections)
set(GG_EMBEDDED_DEFS EIGEN_NO_MALLOC EIGEN_MPL2_ONLY EIGEN_DONT_VECTORIZE)

add_library(gg_core STATIC ${GG_CORE_SOURCES})
target_include_directories(gg_core PUBLIC core generated)
target_include_directories(gg_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_compile_options(gg_core PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${GG_EMBEDDED_FLAGS}>)
target_compile_definitions(gg_core PUBLIC ${GG_EMBEDDED_DEFS})

add_library(gg_bus STATIC ${GG_BUS_SOURCES})
target_include_directories(gg_bus PUBLIC bus generated core)
target_compile_options(gg_bus PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${GG_EMBEDDED_FLAGS}>
                       $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Werror -ffunction-sections -fdata-sections>)
target_link_libraries(gg_bus PUBLIC gg_core)

add_library(gg_platform_common STATIC platform/common/selftest.cpp platform/common/lockstep.cpp)
target_include_directories(gg_platform_common PUBLIC platform/common)
target_compile_options(gg_platform_common PRIVATE ${GG_EMBEDDED_FLAGS})
target_link_libraries(gg_platform_common PUBLIC gg_bus gg_core)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(platform/cortex_m)
else()
  enable_testing()
  add_subdirectory(tests)
  add_executable(gg_selftest platform/host/selftest_main.cpp)
  target_link_libraries(gg_selftest PRIVATE gg_platform_common)
  option(GG_WITH_LCM "build the SIL executable glider_fw (needs liblcm)" ON)
  if(GG_WITH_LCM)
    add_subdirectory(platform/host)
  endif()
endif()
