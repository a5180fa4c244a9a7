# Writes OUT, the definition of ambd::sim::build_version(): the `git describe --always
# --dirty` of SOURCE_DIR, or FALLBACK (the project version) where SOURCE_DIR is not a git
# checkout (a release tarball) or git is missing. The build runs this script every time (the
# ambd_build_version target), so a commit or an edit changes the stamp without a re-configure;
# file(CONFIGURE) rewrites OUT only when its text changes, so an unchanged describe rebuilds
# nothing. Usage: cmake -DSOURCE_DIR=.. -DOUT=.. -DFALLBACK=.. [-DGIT=..] -P build_version.cmake
set(version "${FALLBACK}")
# Only SOURCE_DIR's own checkout counts: a tarball unpacked inside another repository must not
# take that repository's describe.
if(GIT AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" describe --always --dirty
                  OUTPUT_VARIABLE described RESULT_VARIABLE failed
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT failed AND described)
    set(version "${described}")
  endif()
endif()
file(CONFIGURE OUTPUT "${OUT}" @ONLY CONTENT [[
// Generated at build time by cmake/build_version.cmake; do not edit.
#include "daemon/sim/build_version.hpp"

namespace ambd::sim {

const char* build_version() {
  return "@version@";
}

}  // namespace ambd::sim
]])
