#pragma once
// TILTH_INLINE: force inlining of the small functions of the contact hot path, so the
// contact geometry stays in registers and unused fields of it are never computed.
#if defined(__GNUC__) || defined(__clang__)
#define TILTH_INLINE [[gnu::always_inline]] inline
#else
#define TILTH_INLINE inline
#endif
