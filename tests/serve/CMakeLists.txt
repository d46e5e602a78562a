file(GLOB FLOC_SERVE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_serve_tests SOURCES ${FLOC_SERVE_TEST_SOURCES}
                      LIBS floc_serve floc_app Boost::headers nlohmann_json::nlohmann_json
                           PkgConfig::FFMPEG)

# The page in headless Chromium (playwright-core from package-lock.json, installed by
# scripts/test); frames/s and latency as the browser sees them. EGL.
find_program(FLOC_NODE node)
if(FLOC_NODE)
  add_test(NAME ServeBrowserGLTest.PageStreamsSteersAndRecords
           COMMAND ${FLOC_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_test.mjs
                   $<TARGET_FILE:floc> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch/browser)
  set_tests_properties(ServeBrowserGLTest.PageStreamsSteersAndRecords PROPERTIES LABELS gl
                       TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASS"
                       SKIP_REGULAR_EXPRESSION "SKIPPED: playwright-core is not installed")
  # floc compare's report folder, moved away from its images, opens in Chromium whole.
  add_test(NAME CompareReportGLTest.TheMovedReportShowsEveryImageInChromium
           COMMAND ${FLOC_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_test.mjs
                   $<TARGET_FILE:floc> ${CMAKE_BINARY_DIR}/test-scratch/report-browser)
  set_tests_properties(CompareReportGLTest.TheMovedReportShowsEveryImageInChromium PROPERTIES
                       LABELS gl TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASS"
                       SKIP_REGULAR_EXPRESSION "SKIPPED: playwright-core is not installed")
endif()
