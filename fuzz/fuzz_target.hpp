#pragma once
// What every harness shares: the documented errors of a parser are expected answers to bad
// bytes; any other exception escaping it is a finding (the harness aborts, libFuzzer keeps the
// input).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "tilth/core/errors.hpp"
#include "tilth/io/checkpoint.hpp"
#include "tilth/io/csv_table.hpp"

namespace tilth_fuzz {

template <class Parse>
void expect_documented_errors(Parse&& parse) {
  try {
    parse();
  } catch (const tilth::parameter_error&) {
  } catch (const tilth::io::csv_error&) {
  } catch (const tilth::io::checkpoint_error&) {
  } catch (const tilth::stability_error&) {  // a loaded state that blows up stops with its diagnosis
  } catch (const std::exception& e) {
    std::fprintf(stderr, "undocumented exception: %s\n", e.what());
    std::abort();
  }
}

}  // namespace tilth_fuzz
