find_package(benchmark REQUIRED)
# bench/<folder>/ holds the benchmarks of one library; a folder joins once it has a CMakeLists.txt.
foreach(folder IN LISTS EXOZERO_LIBRARY_FOLDERS ITEMS app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
