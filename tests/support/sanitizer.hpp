// TUBEWALK_TEST_ASAN is 1 in an AddressSanitizer build: gcc defines __SANITIZE_ADDRESS__, clang
// (the sanitizer tree's compiler, decision 143) only answers __has_feature(address_sanitizer).
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define TUBEWALK_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TUBEWALK_TEST_ASAN 1
#endif
#endif
#ifndef TUBEWALK_TEST_ASAN
#define TUBEWALK_TEST_ASAN 0
#endif
