# The layer rule of DESIGN.md §1, checked on the sources: every project include of a file in a
# layer folder names a header of that layer or of a layer it may use. The layers are listed
# bottom up and a layer may use only layers listed before it, so a violation is either an upward
# include or an include across layers, and no cycle can pass.
#   cmake -DROOT=<source tree> -P cmake/check_layers.cmake
cmake_minimum_required(VERSION 3.22)
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<source tree> -P check_layers.cmake")
endif()

# layer | the layers it may include besides itself, comma-separated
set(layers
  "core|"
  "models|core"
  "config|core"
  "io|core"
  "verification/pointwise|core,models"
  "driver|core,models,config,io,verification/pointwise"
  "calibration|core,models,config,io,verification/pointwise,driver"
  "sph|core,models,config,io,verification/pointwise"
  "verification/studies|core,models,config,io,verification/pointwise,driver,sph"
  "app|core,models,config,io,verification/pointwise,driver,calibration,sph,verification/studies"
  "cli|core,config,app")

set(all_layers "")
foreach(entry IN LISTS layers)
  string(REGEX REPLACE "\\|.*" "" layer "${entry}")
  list(APPEND all_layers ${layer})
endforeach()
set(known "")
set(failures 0)
foreach(entry IN LISTS layers)
  string(REGEX REPLACE "[|,]" ";" parts "${entry}")
  list(GET parts 0 layer)
  list(LENGTH parts count)
  set(allowed "")
  if(count GREATER 1)
    list(SUBLIST parts 1 -1 allowed)
  endif()
  foreach(dependency IN LISTS allowed)
    if(NOT dependency IN_LIST known)
      message(SEND_ERROR "layer table: ${layer} uses ${dependency}, which is not below it")
      math(EXPR failures "${failures} + 1")
    endif()
  endforeach()
  list(APPEND known ${layer})
  list(APPEND allowed ${layer})

  file(GLOB_RECURSE sources "${ROOT}/${layer}/*.cpp" "${ROOT}/${layer}/*.hpp")
  foreach(source IN LISTS sources)
    file(RELATIVE_PATH name "${ROOT}" "${source}")
    file(STRINGS "${source}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" header "${line}")
      # The layer of the header: the listed folder it lies in.
      set(target_layer "")
      foreach(candidate IN LISTS all_layers)
        string(LENGTH "${candidate}/" length)
        string(SUBSTRING "${header}" 0 ${length} prefix)
        if(prefix STREQUAL "${candidate}/")
          set(target_layer "${candidate}")
        endif()
      endforeach()
      if(target_layer STREQUAL "")
        continue()  # a header beside the file or of a library outside the layers
      endif()
      if(NOT target_layer IN_LIST allowed)
        message(SEND_ERROR "${name}: includes ${header} (layer ${target_layer}); "
                           "${layer} may include only: ${allowed}")
        math(EXPR failures "${failures} + 1")
      endif()
    endforeach()
  endforeach()
endforeach()

# Every folder with sources is a layer (or one of the folders outside them).
file(GLOB top RELATIVE "${ROOT}" "${ROOT}/*")
foreach(folder IN LISTS top)
  if(NOT IS_DIRECTORY "${ROOT}/${folder}" OR folder MATCHES "^(\\.|build|tests|bench|fuzz|examples|docs|scripts|cmake$)")
    continue()
  endif()
  file(GLOB_RECURSE sources "${ROOT}/${folder}/*.cpp" "${ROOT}/${folder}/*.hpp")
  if(NOT sources)
    continue()
  endif()
  set(listed FALSE)
  foreach(entry IN LISTS layers)
    string(REGEX REPLACE "[|,]" ";" parts "${entry}")
    list(GET parts 0 layer)
    if(layer STREQUAL folder OR layer MATCHES "^${folder}/")
      set(listed TRUE)
    endif()
  endforeach()
  if(NOT listed)
    message(SEND_ERROR "${folder}/ holds sources but is not a layer in cmake/check_layers.cmake")
    math(EXPR failures "${failures} + 1")
  endif()
endforeach()

if(failures GREATER 0)
  message(FATAL_ERROR "${failures} layer violation(s)")
endif()
message(STATUS "layers: no upward or cross-layer include")
