# The web UI (docs/web.md): web/src bundled with three.js by esbuild (from web/node_modules,
# filled by `npm ci` in scripts/setup.sh; offline afterwards) into BUILD/share/coverit/web,
# which coveritd serves at / (its default --web-dir: BIN/../share/coverit/web).
find_program(COVERIT_NODE node)
set(COVERIT_WEB_DIR ${CMAKE_BINARY_DIR}/share/coverit/web CACHE INTERNAL "The built web UI")
if(COVERIT_NODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/esbuild/package.json)
  set(web_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/src/index.html
    ${CMAKE_CURRENT_SOURCE_DIR}/src/style.css
    ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js
    ${CMAKE_CURRENT_SOURCE_DIR}/src/api.js
    ${CMAKE_CURRENT_SOURCE_DIR}/src/view3d.js
    ${CMAKE_CURRENT_SOURCE_DIR}/src/layout2d.js
    ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
    ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json)
  add_custom_command(
    OUTPUT ${COVERIT_WEB_DIR}/app.js ${COVERIT_WEB_DIR}/index.html ${COVERIT_WEB_DIR}/style.css
    COMMAND ${COVERIT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${COVERIT_WEB_DIR}
    DEPENDS ${web_sources}
    COMMENT "Bundling the web UI (esbuild)")
  add_custom_target(web ALL DEPENDS ${COVERIT_WEB_DIR}/app.js ${COVERIT_WEB_DIR}/index.html ${COVERIT_WEB_DIR}/style.css)
  set(COVERIT_WEB_BUILT ON CACHE INTERNAL "")
else()
  message(STATUS "web UI: not built (needs node and web/node_modules: scripts/setup.sh runs npm ci in web/)")
  set(COVERIT_WEB_BUILT OFF CACHE INTERNAL "")
endif()
