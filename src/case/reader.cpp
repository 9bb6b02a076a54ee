#include "reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"

namespace screwflow::detail {

Section::Section(const toml::table* table, std::string prefix, std::string file)
    : table_(table), prefix_(std::move(prefix)), file_(std::move(file)) {}

std::string Section::full_key(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

void Section::fail(std::string_view key, const std::string& value, const std::string& rule) const {
  // A missing key is most often a misspelt one: name the misspelling instead.
  if (value == "(missing)" && table_) {
    for (const auto& [k, v] : *table_) {
      const std::string other(k.str());
      if (known_.count(other)) continue;
      if (closest_match(other, {std::string(key)}) == key)
        throw InputError(file_, full_key(other), format_value(v),
                         "is not a known key (did you mean '" + full_key(key) + "'?)");
    }
  }
  throw InputError(file_, full_key(key), value, rule);
}

const toml::node* Section::get(std::string_view key) {
  known_.emplace(key);
  if (!table_) return nullptr;
  return table_->get(key);
}

bool Section::has(std::string_view key) {
  return get(key) != nullptr;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

std::string printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u == '\n')
      out += "\\n";
    else if (u == '\t')
      out += "\\t";
    else if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += ch;
  }
  return out;
}

std::string format_value(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (auto f = n.as_floating_point()) {
    os << format_number(f->get());
  } else if (n.is_table()) {
    os << "(a table)";
  } else {
    n.visit([&](auto&& v) { os << v; });
  }
  std::string out = printable(os.str());
  if (out.size() > 60) out = out.substr(0, 57) + "...";
  return out;
}

std::optional<double> Section::opt_number(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  double v;
  if (auto i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else if (auto f = n->as_floating_point()) {
    v = f->get();
  } else {
    fail(key, format_value(*n), "must be a number");
  }
  if (!std::isfinite(v)) fail(key, format_number(v), "must be a finite number");
  return v;
}

double Section::number(std::string_view key) {
  auto v = opt_number(key);
  if (!v) fail(key, "(missing)", "is required");
  return *v;
}

double Section::number_or(std::string_view key, double fallback) {
  return opt_number(key).value_or(fallback);
}

long long Section::integer_or(std::string_view key, long long fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (auto i = n->as_integer()) return i->get();
  // A whole number written as a float (1.0, 2e3) is that whole number.
  if (auto f = n->as_floating_point()) {
    const double v = f->get();
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9.007199254740992e15)
      return static_cast<long long>(v);
  }
  fail(key, format_value(*n), "must be a whole number");
}

bool Section::boolean_or(std::string_view key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (auto b = n->as_boolean()) return b->get();
  fail(key, format_value(*n), "must be true or false");
}

std::optional<std::string> Section::opt_string(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  fail(key, format_value(*n), "must be a string");
}

std::string Section::string_or(std::string_view key, std::string fallback,
                               const std::vector<std::string>& allowed) {
  std::string v = opt_string(key).value_or(std::move(fallback));
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
    std::set<std::string, std::less<>> cands(allowed.begin(), allowed.end());
    std::string hint = closest_match(v, cands);
    fail(key, "\"" + v + "\"",
         "must be one of " + list + (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
  }
  return v;
}

std::optional<std::vector<std::pair<double, double>>> Section::opt_pairs(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const auto* arr = n->as_array();
  const std::string rule = "must be an array of [number, number] pairs";
  if (!arr) fail(key, format_value(*n), rule);
  std::vector<std::pair<double, double>> out;
  for (const auto& item : *arr) {
    const auto* pair = item.as_array();
    if (!pair || pair->size() != 2) fail(key, format_value(item), rule);
    double xy[2];
    for (int k = 0; k < 2; ++k) {
      const auto& e = *pair->get(k);
      if (auto i = e.as_integer()) {
        xy[k] = static_cast<double>(i->get());
      } else if (auto f = e.as_floating_point()) {
        xy[k] = f->get();
      } else {
        fail(key, format_value(item), rule);
      }
      if (!std::isfinite(xy[k])) fail(key, format_value(item), "must hold finite numbers");
    }
    out.emplace_back(xy[0], xy[1]);
  }
  return out;
}

Section Section::section(std::string_view key) {
  const toml::node* n = get(key);
  if (n && !n->is_table()) fail(key, format_value(*n), "must be a table ([" + full_key(key) + "])");
  return Section(n ? n->as_table() : nullptr, full_key(key), file_);
}

void Section::require_positive(std::string_view key, double v) {
  if (!(v > 0)) fail(key, format_number(v), "must be > 0");
}
void Section::require_non_negative(std::string_view key, double v) {
  if (!(v >= 0)) fail(key, format_number(v), "must be >= 0");
}
void Section::require_range(std::string_view key, double v, double lo, double hi, bool lo_open,
                            bool hi_open) {
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok)
    fail(key, format_number(v),
         fmt::format("must be in {}{}, {}{}", lo_open ? "(" : "[", format_number(lo),
                     format_number(hi), hi_open ? ")" : "]"));
}

void Section::finish() {
  if (!table_) return;
  for (const auto& [k, v] : *table_) {
    std::string key(k.str());
    if (known_.count(key)) continue;
    const std::string hint = closest_match(key, known_);
    // An unknown key of 100000 characters made a message of that size: its start is enough.
    if (key.size() > 80)
      key = utf8_prefix(key, 60) + "... (" + std::to_string(key.size()) + " bytes)";
    fail(key, format_value(v),
         "is not a known key" +
             (hint.empty() ? std::string() : " (did you mean '" + full_key(hint) + "'?)"));
  }
}

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string closest_match(std::string_view word,
                          const std::set<std::string, std::less<>>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(3, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace screwflow::detail

namespace screwflow {
std::string printable(std::string_view s) {
  return detail::printable(s);
}

std::string utf8_prefix(std::string_view s, std::size_t n) {
  if (n >= s.size()) return std::string(s);
  // Step back over continuation bytes (10xxxxxx) so the cut falls before a character's first byte.
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return std::string(s.substr(0, n));
}
}  // namespace screwflow
