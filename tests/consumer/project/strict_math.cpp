// A host target with the property TILTH_STRICT_MATH keeps math errno and trapping math: tilth::tilth
// then adds neither flag (GCC and clang define __NO_MATH_ERRNO__ under -fno-math-errno).
#include <cmath>
#include <tilth/core/vec3.hpp>

#if defined(__GNUC__) && defined(__NO_MATH_ERRNO__)
#error "TILTH_STRICT_MATH did not keep -fno-math-errno off this target"
#endif

int main() { return tilth::vec3(3, 4, 0).norm() == 5.0 ? 0 : 1; }
