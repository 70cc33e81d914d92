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
