#pragma once
// Reading case files (TOML). Every key is documented in cases/README.md.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "screwflow/case/case.hpp"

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

// Limits on what is read (bad input beyond them, exit status 2).
inline constexpr std::size_t kMaxCaseFileBytes = std::size_t{16} << 20;  // case files: 16 MiB
// Data files: CSV priors, walls.csv and the other DEM result files, LIGGGHTS dumps and logs: 1 GiB.
inline constexpr std::size_t kMaxDataFileBytes = std::size_t{1} << 30;
inline constexpr std::size_t kMaxNameBytes = 200;     // the case's name
inline constexpr double kMaxNonlocalAmplitude = 100;  // model.nonlocal_amplitude in [0, 100]
// The source name of a case read from standard input (load_case("-")).
inline constexpr const char* kStdinSource = "<stdin>";

// s with control characters shown as escapes (\n, \t, \x1b), so that a name in a message or a
// report stays one line and sends nothing to the terminal.
std::string printable(std::string_view s);

// The longest prefix of s of at most n bytes that does not split a UTF-8 character (a message cut
// to length must stay valid UTF-8: the Python module decodes it).
std::string utf8_prefix(std::string_view s, std::size_t n);

// Reads an input file whole: a regular file (after symbolic links) of at most max_bytes, or
// standard input for "-" (at most max_bytes). what names it in messages ("case file"). Throws
// InputError naming the path, what and the rule: no such file, a directory, a device or FIFO, too
// large, a symlink loop, a path too long, permission denied (the OS's own words for the rest).
std::string read_input_file(const std::string& path, std::size_t max_bytes,
                            const std::string& what);

// The same checks without reading, for readers that stream a large file.
void check_input_file(const std::string& path, std::size_t max_bytes, const std::string& what);

// TOML text whose keys or table names have more dotted parts than this is bad input: the parser
// recurses once a part, and tens of thousands of them ("[a.a.a. ...]") overflow the stack.
inline constexpr std::size_t kMaxTomlKeyParts = 128;
// Throws InputError naming source, the line and the key's first 40 characters for a key or table
// name of more than kMaxTomlKeyParts dotted parts; call it before toml::parse on text from outside.
void check_toml_nesting(std::string_view text, const std::string& source);

// The DEM's step counts, for screwflow dem and export-liggghts alike: a screw turn of at most
// kMaxDemStepsPerTurn time steps (2 pi / (omega dt)) and a contact time of at most
// kMaxDemStepsPerContact (t_c / dt); beyond them the counts overflow (dt = 1e-300 s gave
// -9223372036854775808 steps a turn) or a run takes weeks.
inline constexpr double kMaxDemStepsPerTurn = 1e10;
inline constexpr double kMaxDemStepsPerContact = 1e6;
// Throws InputError naming the time step's key (dem.time_step, or dem.time_step_fraction when no
// time step is given) and, for the turn, operation.speed beside it. time_step_s and contact_time_s
// are those of the contact law (dem::contact_parameters, liggghts::contact_set).
void check_dem_step_counts(const CaseSpec& c, double time_step_s, double contact_time_s);

// Reads a case file and applies overrides of the form "section.key=value" (value in TOML syntax;
// a bare word is taken as a string). Throws InputError on any problem, before anything is computed.
// A path of "-" reads the case from standard input. A value that came from an override, and breaks
// a rule, is blamed on it ("--set friction.shaft=-1: ...") rather than on the file.
CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from text; source names it in messages.
CaseSpec parse_case(std::string_view toml_text, const std::string& source,
                    const std::vector<std::string>& overrides = {});

// The rules a CaseSpec must satisfy (shaft < barrel, pitch > 0, ...). Throws InputError.
void validate_case(const CaseSpec& c);

// The rules of model.kinematics = "sheared" on the channel: a shaft (shaft_diameter > 0) and barrel
// friction > 0. Throws InputError. Checked when a sheared case is read and whenever sweep or
// optimize set a parameter of one; validate_case() does not, since the DEM and the rigid plug take
// both.
void validate_sheared_channel(const CaseSpec& c);

}  // namespace screwflow
