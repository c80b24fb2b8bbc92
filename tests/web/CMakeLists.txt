# The browser test of the web UI (tests/web/ui_test.mjs): Playwright (playwright-core from
# web/node_modules) drives Debian's chromium headless against coveritd --dry-run.
# Registered when node, chromium, the built UI and playwright-core are there, in plain
# builds only (the API under the sanitizers is covered by test_jobs_api_projects).
find_program(COVERIT_CHROMIUM NAMES chromium chromium-browser)
if(NOT COVERIT_SANITIZE AND COVERIT_NODE AND COVERIT_CHROMIUM AND COVERIT_WEB_BUILT AND EXISTS ${PROJECT_SOURCE_DIR}/web/node_modules/playwright-core/package.json)
  add_test(NAME test_web_ui
    COMMAND ${COVERIT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/ui_test.mjs
      --coveritd $<TARGET_FILE:coveritd>
      --web-dir ${COVERIT_WEB_DIR}
      --models-dir ${COVERIT_DATA_DIR}/meshes
      --web-src ${PROJECT_SOURCE_DIR}/web
      --chromium ${COVERIT_CHROMIUM}
      --out ${CMAKE_BINARY_DIR}/test-artifacts/web)
  set_tests_properties(test_web_ui PROPERTIES TIMEOUT 600 PROCESSORS 2)
else()
  message(STATUS "test_web_ui: not registered (needs node, chromium, web/node_modules: scripts/setup.sh)")
endif()
