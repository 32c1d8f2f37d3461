# Tools over the library: arm_survey runs the derived defaults on seeded random arms
# (random_arm.hpp, also used by the tests; docs/arms.md).
add_executable(arm_survey arm_survey.cpp)
target_link_libraries(arm_survey PRIVATE cadapt fmt::fmt cadapt_warnings)
target_include_directories(arm_survey PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
