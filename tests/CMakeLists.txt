find_package(GTest REQUIRED)
include(GoogleTest)
# tests/<folder>/ mirrors the library folders; a folder joins once it has a CMakeLists.txt.
# fuzz/: the corpus replay (gcc, every build) and, with -DEXOZERO_FUZZ=ON, the libFuzzer targets.
foreach(folder IN LISTS EXOZERO_LIBRARY_FOLDERS ITEMS scenarios app e2e python fuzz docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
