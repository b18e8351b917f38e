find_package(GTest REQUIRED)
add_executable(gg_tests
  test_polar_table.cpp test_moving_mass_singular.cpp test_estimator.cpp test_mission.cpp
  test_robustness.cpp test_bus.cpp test_fault_monitor.cpp test_identification.cpp test_polar_fit.cpp test_lockstep.cpp test_navigation.cpp test_mission_upload.cpp test_alpha_hold.cpp
  heap_guard.cpp)
target_link_libraries(gg_tests PRIVATE gg_platform_common gg_bus gg_core GTest::gtest_main)
target_compile_options(gg_tests PRIVATE -Wall -Wextra -Werror)
# The heap guard counts every allocation through malloc, and operator new on top of it.
target_link_options(gg_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
include(GoogleTest)
gtest_discover_tests(gg_tests)
