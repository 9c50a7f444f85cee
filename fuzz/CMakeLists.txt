# Fuzz targets (issue 13). Each target file defines libFuzzer's entry point. In the normal build
# each links with replay_main.cpp and ctest runs it over its corpus and a fixed-seed set of
# mutated inputs; with SHEARBAND_FUZZ=ON and clang (scripts/fuzz.sh) each links with libFuzzer
# instead, for the long, coverage-guided search.
set(SHEARBAND_FUZZ_TARGETS config_loader table_loader model_update)
foreach(target ${SHEARBAND_FUZZ_TARGETS})
  if(SHEARBAND_FUZZ)
    add_executable(fuzz_${target} ${target}.cpp finding.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} ${target}.cpp finding.cpp replay_main.cpp)
  endif()
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${target} PRIVATE shearband_driver)
endforeach()

if(NOT SHEARBAND_FUZZ)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  add_test(NAME "fuzz: configuration files (corpus and 3000 mutated inputs)"
           COMMAND fuzz_config_loader --inputs 3000 ${PROJECT_SOURCE_DIR}/examples/drive
                   ${corpus}/config)
  add_test(NAME "fuzz: table files (corpus and 3000 mutated inputs)"
           COMMAND fuzz_table_loader --inputs 3000 ${corpus}/table)
  add_test(NAME "fuzz: model updates (corpus and 20000 mutated inputs)"
           COMMAND fuzz_model_update --inputs 20000 ${corpus}/model_update)
  set_tests_properties("fuzz: configuration files (corpus and 3000 mutated inputs)"
                       "fuzz: table files (corpus and 3000 mutated inputs)"
                       "fuzz: model updates (corpus and 20000 mutated inputs)"
                       PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                                  PASS_REGULAR_EXPRESSION "no finding")
endif()
