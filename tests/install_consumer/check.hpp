// CHECK(condition, message...) for the install consumers: prints the failed condition and exits
// with 1, so that run.cmake fails naming it.
#pragma once

#include <cstdio>
#include <cstdlib>

#define CHECK(cond, ...)                                                              \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      std::fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond);   \
      std::fprintf(stderr, __VA_ARGS__);                                              \
      std::fprintf(stderr, "\n");                                                     \
      std::exit(1);                                                                   \
    }                                                                                 \
  } while (0)
