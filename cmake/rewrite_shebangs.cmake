# install(SCRIPT): the installed nodes start the Python the workspace was built with
# (PYTHON_EXECUTABLE, e.g. /usr/bin/python3), not whichever python3 is first on PATH.
# catkin_install_python only rewrites "#!/usr/bin/env python"; ours say python3.
file(GLOB _scripts "$ENV{DESTDIR}${FASTORIENT_BIN}/*")
foreach(_f ${_scripts})
  file(READ "${_f}" _body)
  if(_body MATCHES "^#![ \t]*/usr/bin/env[ \t]+python3?[\r\n]")
    string(REGEX REPLACE "^#![^\r\n]*" "#!${FASTORIENT_PYTHON}" _body "${_body}")
    file(WRITE "${_f}" "${_body}")
  endif()
endforeach()
