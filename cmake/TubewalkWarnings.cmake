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
  # Eigen 3.4 (Memory.h) takes glibc's malloc as 16-byte aligned unless __SANITIZE_ADDRESS__ is
  # defined (gcc defines it under -fsanitize=address), and otherwise allocates by malloc + an
  # offset. Debian's uninstrumented libompl allocates with plain malloc, and its exported Eigen
  # templates (JacobiSVD::allocate, ~PartialPivLU, ...) bind to ours across the library boundary,
  # so one side freed the other's blocks (decision 117). ASan's malloc is 16-byte aligned on
  # x86_64 (test EigenAlignment.HeapBlocksAreAligned checks it), so both sides use plain malloc.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
