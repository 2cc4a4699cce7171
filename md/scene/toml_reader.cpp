#include "toml_reader.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace granular::scene {

namespace {
// A bound as written: whole numbers in full (particles up to 2147483647, not 2.14748e+09).
std::string bound_text(double v) {
  if (v == std::trunc(v) && std::abs(v) < 0x1p53) return fmt::format("{:.0f}", v);
  return fmt::format("{:g}", v);
}
}  // namespace

std::string Range::bounds() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return fmt::format(" in {}{}, {}{}", lo_open ? '(' : '[', bound_text(lo), bound_text(hi),
                       hi_open ? ')' : ']');
  if (has_lo) return fmt::format(" {} {}", lo_open ? ">" : ">=", bound_text(lo));
  if (has_hi) return fmt::format(" {} {}", hi_open ? "<" : "<=", bound_text(hi));
  return "";
}

std::string Range::describe() const {
  return "a finite number" + bounds();
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

TableReader::TableReader(const toml::table& table, std::string section, std::string origin)
    : table_(table), section_(std::move(section)), origin_(std::move(origin)) {}

const toml::node* TableReader::lookup(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  return table_.get(key);
}

std::string TableReader::where(const toml::node* node) const {
  if (node && node->source().begin.line > 0)
    return fmt::format("{}:{}", origin_, node->source().begin.line);
  return origin_;
}

void TableReader::fail(const std::string& key, const std::string& what) const {
  const toml::node* node = table_.get(key);
  std::string prefix = section_.empty() ? key : fmt::format("[{}] {}", section_, key);
  // "key = value: rule" when the message starts with the value, else "key: message".
  const char* join = what.rfind("= ", 0) == 0 ? " " : ": ";
  throw SceneError(fmt::format("{}: {}{}{}", where(node), prefix, join, what));
}

static std::string render(const toml::node& node) {
  if (auto v = node.value<double>()) return fmt::format("{:g}", *v);
  if (auto s = node.value<std::string>()) return fmt::format("\"{}\"", *s);
  if (auto b = node.value<bool>()) return *b ? "true" : "false";
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  return "a value";
}

std::optional<double> TableReader::real(const std::string& key, Range range) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  std::optional<double> v;
  if (node->is_floating_point() || node->is_integer()) v = node->value<double>();
  if (!v) fail(key, fmt::format("= {}: must be {}", render(*node), range.describe()));
  if (!range.contains(*v)) fail(key, fmt::format("= {:g}: must be {}", *v, range.describe()));
  return v;
}

double TableReader::real(const std::string& key, Range range, double fallback) {
  return real(key, range).value_or(fallback);
}

TableReader::NumberOrWord TableReader::real_or_word(const std::string& key, Range range,
                                                    const std::string& word) {
  const toml::node* node = lookup(key);
  if (!node) return {};
  if (node->is_string() && *node->value<std::string>() == word) return {std::nullopt, true};
  std::optional<double> v;
  if (node->is_floating_point() || node->is_integer()) v = node->value<double>();
  if (!v || !range.contains(*v))
    fail(key, fmt::format("= {}: must be {} or \"{}\"", render(*node), range.describe(), word));
  return {v, false};
}

std::optional<std::int64_t> TableReader::integer(const std::string& key, Range range) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (!node->is_integer()) {
    fail(key, fmt::format("= {}: must be an integer{}", render(*node), range.bounds()));
  }
  const auto v = *node->value<std::int64_t>();
  if (!range.contains(static_cast<double>(v)))
    fail(key, fmt::format("= {}: must be an integer{}", v, range.bounds()));
  return v;
}

std::int64_t TableReader::integer(const std::string& key, Range range, std::int64_t fallback) {
  return integer(key, range).value_or(fallback);
}

std::optional<std::string> TableReader::string(const std::string& key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (!node->is_string()) fail(key, fmt::format("= {}: must be a string", render(*node)));
  return *node->value<std::string>();
}

std::optional<bool> TableReader::boolean(const std::string& key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (!node->is_boolean()) fail(key, fmt::format("= {}: must be true or false", render(*node)));
  return *node->value<bool>();
}

const toml::table* TableReader::table(const std::string& key) {
  const toml::node* node = lookup(key);
  if (!node) return nullptr;
  if (!node->is_table()) fail(key, fmt::format("= {}: must be a table", render(*node)));
  return node->as_table();
}

void TableReader::reject_unknown_keys() const {
  for (const auto& [k, node] : table_) {
    const std::string key(k.str());
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string valid;
    for (const auto& kn : known_) valid += (valid.empty() ? "" : ", ") + kn;
    const std::string near = nearest(key, known_);
    const std::string hint = near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near);
    const std::string label = section_.empty()
                                  ? fmt::format("unknown section or key '{}'", key)
                                  : fmt::format("unknown key '{}' in [{}]", key, section_);
    throw SceneError(fmt::format("{}: {}{}; valid: {}", where(&node), label, hint, valid));
  }
}

void TableReader::accept_only(const std::vector<std::string>& keys) {
  for (const auto& key : keys)
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  reject_unknown_keys();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(word, c);
    // A truncated name ("heat" for "heating") is as near as a one-letter slip.
    if (word.size() >= 3 && (c.rfind(word, 0) == 0 || word.rfind(c, 0) == 0))
      d = std::min<std::size_t>(d, 1);
    if (d < best_distance) best_distance = d, best = c;
  }
  return best;
}

}  // namespace granular::scene
