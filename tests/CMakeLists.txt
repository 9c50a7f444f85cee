include(Catch)
set(SHEARBAND_TEST_TEMPORARY_DIR ${CMAKE_BINARY_DIR}/test-temporary)
file(MAKE_DIRECTORY ${SHEARBAND_TEST_TEMPORARY_DIR})
# One test executable per layer, mirroring the source folders.
function(shearband_test_layer name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp ${sources})
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_${name} PRIVATE ${ARGN} Catch2::Catch2)
  target_compile_definitions(test_${name} PRIVATE
    SHEARBAND_EXECUTABLE="$<TARGET_FILE:shearband>"
    SHEARBAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHEARBAND_TEST_TEMPORARY_DIR="${SHEARBAND_TEST_TEMPORARY_DIR}")
  add_dependencies(test_${name} shearband)
  # One thread per test: ctest runs tests side by side on a shared machine, where threads that
  # wait for each other at every loop are slower than one (docs/sph.md, Threads); a test of the
  # thread count sets it in its scene file. One variable only: catch_discover_tests passes a
  # list-valued ENVIRONMENT on as separate arguments, so a second variable would be lost (the
  # tests' temporary folder is set by catch_main.cpp instead).
  catch_discover_tests(test_${name} TEST_PREFIX "${name}: " WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endfunction()

shearband_test_layer(models shearband_models shearband_pointwise shearband_config)
shearband_test_layer(config shearband_config shearband_models)
shearband_test_layer(io shearband_io Threads::Threads)
shearband_test_layer(verification shearband_pointwise shearband_studies shearband_sph)
shearband_test_layer(driver shearband_driver)
shearband_test_layer(calibration shearband_calibration)
shearband_test_layer(sph shearband_sph)
shearband_test_layer(cli shearband_studies)

# The layer rule (cmake/check_layers.cmake) on the tree, and on two fixtures it must refuse.
add_test(NAME "layers: no upward or cross-layer include"
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME "layers: an upward include is refused"
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/upward
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties("layers: an upward include is refused" PROPERTIES
  PASS_REGULAR_EXPRESSION "models/upward_include.hpp: includes driver/drive.hpp")
add_test(NAME "layers: an include across layers is refused"
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/across
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties("layers: an include across layers is refused" PROPERTIES
  PASS_REGULAR_EXPRESSION "sph/across_include.hpp: includes driver/drive.hpp")
