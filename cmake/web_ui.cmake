# The dashboard's assets (web/ui, docs/web-api.md "The dashboard"): `npm ci` into the build
# folder (node_modules there, never in the source tree), then esbuild (web/ui/build.mjs) into
# build/<preset>/web/ui/dist, where a dev run of build/<preset>/ambd finds them
# (web::default_ui_dir). Each step runs again only when its inputs change: npm ci when
# package.json or package-lock.json does, the bundle when a file of web/ui does. npm ci
# downloads once (then from npm's cache); the bundle needs no network.
find_program(AMBD_NODE node)
find_program(AMBD_NPM npm)
if(NOT AMBD_NODE OR NOT AMBD_NPM)
  message(FATAL_ERROR "web/ui: the dashboard's build needs node and npm "
                      "(scripts/setup-deps.sh installs Debian's nodejs and npm)")
endif()

set(AMBD_UI_SOURCE ${PROJECT_SOURCE_DIR}/web/ui)
set(AMBD_UI_BUILD ${PROJECT_BINARY_DIR}/web/ui)
set(AMBD_UI_DIST ${AMBD_UI_BUILD}/dist)
set(AMBD_UI_NODE_MODULES ${AMBD_UI_BUILD}/node_modules)
file(MAKE_DIRECTORY ${AMBD_UI_BUILD})

# --ignore-scripts: no package's install script runs (esbuild's only checks its binary, which
# its platform package brings).
add_custom_command(
  OUTPUT ${AMBD_UI_BUILD}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${AMBD_UI_SOURCE}/package.json
          ${AMBD_UI_SOURCE}/package-lock.json ${AMBD_UI_BUILD}/
  COMMAND ${AMBD_NPM} ci --ignore-scripts --no-audit --no-fund --prefer-offline --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${AMBD_UI_BUILD}/npm-ci.stamp
  WORKING_DIRECTORY ${AMBD_UI_BUILD}
  DEPENDS ${AMBD_UI_SOURCE}/package.json ${AMBD_UI_SOURCE}/package-lock.json
  COMMENT "web/ui: npm ci (node_modules in ${AMBD_UI_BUILD})"
  VERBATIM)

file(GLOB_RECURSE AMBD_UI_SOURCES CONFIGURE_DEPENDS ${AMBD_UI_SOURCE}/src/*)
add_custom_command(
  OUTPUT ${AMBD_UI_DIST}/index.html
  COMMAND ${AMBD_NODE} ${AMBD_UI_SOURCE}/build.mjs ${AMBD_UI_DIST} ${AMBD_UI_NODE_MODULES}
  DEPENDS ${AMBD_UI_BUILD}/npm-ci.stamp ${AMBD_UI_SOURCE}/build.mjs ${AMBD_UI_SOURCE}/index.html
          ${AMBD_UI_SOURCES}
  COMMENT "web/ui: bundle (esbuild) into ${AMBD_UI_DIST}"
  VERBATIM)
add_custom_target(ambd_ui ALL DEPENDS ${AMBD_UI_DIST}/index.html)
# The binary is not whole without its dashboard (and the package installs both).
add_dependencies(ambd ambd_ui)
