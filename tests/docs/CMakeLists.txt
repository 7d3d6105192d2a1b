# The documentation's own checks (test_docs.py): every relative link in README.md and docs/
# resolves, and every command of the README's tour runs. Debian's python3, no packages.
find_program(EXOZERO_DOCS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT EXOZERO_DOCS_PYTHON)
  find_program(EXOZERO_DOCS_PYTHON python3 REQUIRED)
endif()
add_test(NAME docs.links COMMAND ${EXOZERO_DOCS_PYTHON} -m unittest -v test_docs.Links
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(docs.links PROPERTIES TIMEOUT 60 ENVIRONMENT "EXOZERO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# The tour uses the Python package too, so it needs the whole build.
if(TARGET exozero_python)
  add_test(NAME docs.readme_tour COMMAND ${EXOZERO_DOCS_PYTHON} -m unittest -v test_docs.Tour
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(docs.readme_tour PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE
    ENVIRONMENT "EXOZERO_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXOZERO_BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()
