include(${CMAKE_CURRENT_LIST_DIR}/csfaSanitize.cmake)
# Warnings are a private property of csfa's own targets, never global flags. Every csfa target calls
# this, so it also applies the sanitizers when CSFA_SANITIZE is on.
function(csfa_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-unused-parameter>)
  csfa_sanitize(${target})
endfunction()
