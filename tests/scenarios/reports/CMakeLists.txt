# report.html (scenarios/reports/report_html.h) in a real browser: Debian's chromium, headless,
# opens the page of a short run and of a sweep (test_report_page.py). scripts/setup.sh --test
# installs chromium; without it the test fails and says so. The screenshots are kept in
# <build>/test_artifacts/.
find_program(EXOZERO_REPORT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT EXOZERO_REPORT_PYTHON)
  find_program(EXOZERO_REPORT_PYTHON python3 REQUIRED)
endif()
add_test(NAME scenarios.report_page COMMAND ${EXOZERO_REPORT_PYTHON} -m unittest -v test_report_page
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(scenarios.report_page PROPERTIES TIMEOUT 600
  ENVIRONMENT "EXOZERO_CLI=$<TARGET_FILE:exozero>;EXOZERO_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXOZERO_ARTIFACTS=${CMAKE_BINARY_DIR}/test_artifacts")
