#pragma once
// The example programs' entries. Each program's code (examples/<name>/<name>.cpp) lives in a
// namespace of its own and is compiled once in the programs' library, whose unity translation
// units share the template instances of the engine, CLI11 and nlohmann-json among programs;
// each executable is a one-line main (examples/<name>/main.cpp).
namespace tilth_examples {
namespace impact {
int run(int argc, char** argv);
}
namespace settle {
int run(int argc, char** argv);
}
namespace doe {
int run(int argc, char** argv);
}
namespace contact_curve {
int run(int argc, char** argv);
}
namespace straw_compression {
int run(int argc, char** argv);
}
namespace calibrate_straw {
int run(int argc, char** argv);
}
namespace soil_shear {
int run(int argc, char** argv);
}
namespace direct_shear {
int run(int argc, char** argv);
}
}  // namespace tilth_examples
