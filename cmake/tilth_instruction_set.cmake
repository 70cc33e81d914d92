# The instruction set of this project's own programs and tests (never exported: a host
# project compiles tilth's headers with its own flags).
#
#   TILTH_INSTRUCTION_SET=auto     x86-64-v4 (AVX-512) or else x86-64-v3 (AVX2 + FMA): the
#                                  first that the compiler knows and the machine that builds
#                                  can run, else the compiler default
#   TILTH_INSTRUCTION_SET=generic  the compiler default (binaries for any x86-64; use it when
#                                  the programs run on another machine than the one that builds)
#   TILTH_INSTRUCTION_SET=<arch>   -march=<arch>, e.g. native, x86-64-v3, znver4
#
# Why: the contact kernel is scalar double arithmetic on short 3-vectors. With two-operand SSE2
# a third of its instructions are register copies; three-operand AVX and fused multiply-add
# take the Hertz-Mindlin pair loop from about 400 to 300 instructions per contact. The lane
# pair loop evaluates the law across contacts in SIMD lanes; AVX-512's 32 vector registers and
# masks took dense 15-17 % faster than AVX2 on this project's Zen 5 VM (settle the same). Rounding
# differs from a generic build (fused multiply-add), so results are reproducible per build,
# as they are per thread count.
include(CheckCXXCompilerFlag)
include(CheckCXXSourceRuns)

set(TILTH_INSTRUCTION_SET "auto" CACHE STRING "Instruction set of tilth's programs and tests: auto, generic, or a -march value")

function(tilth_instruction_set target)
  set(choice "${TILTH_INSTRUCTION_SET}")
  if(TILTH_SANITIZE)
    set(choice generic)  # sanitizer builds check the code, not its speed
  endif()
  set(flag "")
  if(choice STREQUAL "auto")
    if(NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
      check_cxx_compiler_flag(-march=x86-64-v4 TILTH_COMPILER_HAS_X86_64_V4)
      if(TILTH_COMPILER_HAS_X86_64_V4)
        check_cxx_source_runs([=[
          int main() {
            __builtin_cpu_init();
            // x86-64-v4 adds these AVX-512 subsets to x86-64-v3.
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                   __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("avx512f") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512cd") &&
                   __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") ? 0 : 1;
          }]=] TILTH_MACHINE_RUNS_X86_64_V4)
        if(TILTH_MACHINE_RUNS_X86_64_V4)
          set(flag -march=x86-64-v4)
        endif()
      endif()
      check_cxx_compiler_flag(-march=x86-64-v3 TILTH_COMPILER_HAS_X86_64_V3)
      if(NOT flag AND TILTH_COMPILER_HAS_X86_64_V3)
        check_cxx_source_runs([=[
          int main() {
            __builtin_cpu_init();
            // The x86-64-v3 features both GCC and clang can ask for (clang 14 knows no "f16c").
            return __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
                   __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
                   __builtin_cpu_supports("bmi2") ? 0 : 1;
          }]=] TILTH_MACHINE_RUNS_X86_64_V3)
        if(TILTH_MACHINE_RUNS_X86_64_V3)
          set(flag -march=x86-64-v3)
        endif()
      endif()
    endif()
  elseif(NOT choice STREQUAL "generic")
    set(flag -march=${choice})
  endif()
  if(flag)
    target_compile_options(${target} INTERFACE ${flag})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 12.3 AND
       flag MATCHES "x86-64-v4|native|avx512|znver[45]|sapphirerapids|icelake|skylake-avx512")
      # GCC before 12.3 warns inside its own AVX-512 intrinsics (the deliberately undefined
      # operand of _mm256_undefined_pd and kin, reached from Eigen's packet code): GCC bug
      # 105593. The sanitize preset (generic, -O1) keeps both warnings on for our code.
      target_compile_options(${target} INTERFACE -Wno-maybe-uninitialized -Wno-uninitialized)
    endif()
    message(STATUS "tilth: programs and tests built with ${flag} (TILTH_INSTRUCTION_SET=${TILTH_INSTRUCTION_SET}; 'generic' for portable binaries)")
  else()
    message(STATUS "tilth: programs and tests built for the compiler's default instruction set (TILTH_INSTRUCTION_SET=${TILTH_INSTRUCTION_SET})")
  endif()
endfunction()
