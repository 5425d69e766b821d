# vrf_options: flags every vrf target builds with (warnings, sanitizers).
add_library(vrf_options INTERFACE)
target_compile_options(vrf_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(VRF_SANITIZE)
  target_compile_options(vrf_options INTERFACE -fsanitize=${VRF_SANITIZE} -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(vrf_options INTERFACE -fsanitize=${VRF_SANITIZE})
endif()
if(VRF_FUZZ)
  # Instrument the library for coverage; the fuzz executables add -fsanitize=fuzzer themselves.
  target_compile_options(vrf_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(vrf_options INTERFACE -fsanitize=address,undefined)
endif()
