#pragma once
// The bench programs, each a function of its command line (programs.cpp); returns the exit code.
namespace tilth::bench {
int settle_main(int argc, char** argv);
int dense_main(int argc, char** argv);
int bonded_main(int argc, char** argv);
int clumps_main(int argc, char** argv);
}  // namespace tilth::bench
