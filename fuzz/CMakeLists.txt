# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCADAPT_BUILD_FUZZ=ON
add_executable(config_fuzz config_fuzz.cpp)
target_compile_options(config_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(config_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(config_fuzz PRIVATE cadapt)
