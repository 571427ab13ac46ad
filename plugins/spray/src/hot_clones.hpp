// The step's hot functions, built twice on x86-64 with GCC: for the
// baseline and for AVX2 (three-operand VEX instructions, no register copies
// between SSE2's two-operand ones), the CPU's pick made when the plugin
// loads. target("avx2") enables no FMA and the compiler reorders no
// floating-point arithmetic either way, so both give the same bits (the
// build with only the portable kernels has no clones: build.sh test
// compares its outputs with the full build's).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_SPRAY_HOT __attribute__((target_clones("avx2", "default")))
#else
#define FOUNTAIN_SPRAY_HOT
#endif
