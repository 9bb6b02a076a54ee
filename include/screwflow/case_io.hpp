#pragma once
// Reading case files (TOML). Every key is documented in cases/README.md.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "screwflow/case.hpp"

namespace screwflow {

// Bad input: names the file, the key, the value and the rule that was broken.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string value, std::string rule);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string file_, key_, value_, rule_;
};

// Reads a case file and applies overrides of the form "section.key=value" (value in TOML syntax;
// a bare word is taken as a string). Throws InputError on any problem, before anything is computed.
CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from text; source names it in messages.
CaseSpec parse_case(std::string_view toml_text, const std::string& source,
                    const std::vector<std::string>& overrides = {});

// The rules a CaseSpec must satisfy (shaft < barrel, pitch > 0, ...). Throws InputError.
void validate_case(const CaseSpec& c);

}  // namespace screwflow
