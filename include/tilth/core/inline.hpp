#pragma once
// TILTH_INLINE: force inlining of the small functions of the contact hot path, so the
// contact geometry stays in registers and unused fields of it are never computed.
// TILTH_LAMBDA_INLINE: the same for a lambda, written after its parameter list.
#if defined(__GNUC__) || defined(__clang__)
#define TILTH_INLINE [[gnu::always_inline]] inline
#define TILTH_LAMBDA_INLINE __attribute__((always_inline))
#else
#define TILTH_INLINE inline
#define TILTH_LAMBDA_INLINE
#endif

// TILTH_NO_ALIAS_LOOP: before a loop whose arrays do not overlap (nor one iteration's writes
// another's reads), so the vectoriser needs no run-time alias checks - a loop with many arrays
// otherwise exceeds the compiler's limit on such checks and stays scalar.
#if defined(__clang__)
#define TILTH_NO_ALIAS_LOOP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define TILTH_NO_ALIAS_LOOP _Pragma("GCC ivdep")
#else
#define TILTH_NO_ALIAS_LOOP
#endif
