#pragma once
// Helpers of the case-reading tests: a case text with one piece replaced, and the InputError that
// a case text raises.

#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "screwflow/case/case_io.hpp"

namespace screwflow::testing {

// text with its first occurrence of from replaced by to (which must occur).
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// The InputError of parse_case on text with the --set overrides sets (fails if none is thrown).
inline InputError error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_case(text, "x.toml", sets);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError thrown");
  throw;  // unreachable
}

}  // namespace screwflow::testing
