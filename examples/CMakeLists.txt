# Builds the examples against an installed cadapt, as a user's project would.
cmake_minimum_required(VERSION 3.22)
project(cadapt_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(cadapt REQUIRED)
add_executable(paper_controller paper_controller.cpp)
target_link_libraries(paper_controller PRIVATE cadapt::cadapt)
