# Installs the headers of one folder of asmc under include/asmc/FOLDER with
# their includes of asmc's own folders written as the installed package
# names them: "core/scenario.h" becomes "asmc/core/scenario.h", so a
# consumer's include root is include/ and a folder of its own named core/
# shadows nothing. Run by cmake --install (asmc_install_headers).
#   ASMC_HEADER_SOURCE  the source folder
#   ASMC_HEADER_DEST    the installed folder (under the prefix)
file(GLOB headers RELATIVE "${ASMC_HEADER_SOURCE}" "${ASMC_HEADER_SOURCE}/*.h")
set(dest "$ENV{DESTDIR}${ASMC_HEADER_DEST}")
file(MAKE_DIRECTORY "${dest}")
foreach(h ${headers})
  file(READ "${ASMC_HEADER_SOURCE}/${h}" text)
  string(REGEX REPLACE "#include \"(core|tuning|identification|deploy|cluster|app)/" "#include \"asmc/\\1/" text
         "${text}")
  set(out "${dest}/${h}")
  if(EXISTS "${out}")
    file(READ "${out}" old)
    if(old STREQUAL text)
      message(STATUS "Up-to-date: ${out}")
      continue()
    endif()
  endif()
  message(STATUS "Installing: ${out}")
  file(WRITE "${out}" "${text}")
endforeach()
