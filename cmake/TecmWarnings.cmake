# Warnings and sanitizers, applied to our own targets only (never to third-party code).
add_library(tecm_options INTERFACE)
add_library(tecm::options ALIAS tecm_options)
target_compile_features(tecm_options INTERFACE cxx_std_20)
target_compile_options(tecm_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
# GCC 12 warns -Wrestrict inside libstdc++'s std::string concatenation, a
# known false positive (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(tecm_options INTERFACE -Wno-restrict)
endif()
if(TECM_SANITIZE)
  target_compile_options(tecm_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(tecm_options INTERFACE -fsanitize=address,undefined)
endif()
if(TECM_LIBFUZZER)
  target_compile_options(tecm_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(tecm_options INTERFACE -fsanitize=address,undefined)
endif()
