# Build-interface target carrying the project's warning and sanitizer flags. Linked PRIVATE, so
# nothing of it reaches a consumer of the installed package.
add_library(tubewalk_warnings INTERFACE)
target_compile_options(tubewalk_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
  $<$<BOOL:${TUBEWALK_WERROR}>:-Werror>)

if(TUBEWALK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TUBEWALK_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14; preset fuzz)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(TUBEWALK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
