# CSFA_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on csfa's own targets, as target
# properties (never global flags). scripts/test.sh --sanitize builds this way into build-asan.
option(CSFA_SANITIZE "Build csfa's own targets with -fsanitize=address,undefined" OFF)

function(csfa_sanitize target)
  if(CSFA_SANITIZE)
    # Undefined behaviour aborts the test that hit it instead of printing and going on. -O1 (the usual
    # optimisation for ASan) comes after the build type's -O3 and wins: it compiles the CGAL-heavy
    # sources in about half the time and keeps stack traces exact.
    target_compile_options(${target} PRIVATE
      -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
