// Typed, range-checked reads from one TOML table. Every key a section knows is asked for, present
// or not, so that the reader can then name any key it was not asked for and suggest the nearest
// valid one. All failures are SceneError with "origin:line: [section] key = value: allowed".
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scene.hpp"

namespace granular::scene {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // true: lo itself is not allowed
  bool hi_open = false;
  std::string describe() const;  // "a finite number in (0, 1]"
  std::string bounds() const;    // " in (0, 1]", " >= 2", or ""
  bool contains(double v) const;
};

inline Range positive() {
  return {0.0, std::numeric_limits<double>::infinity(), true, false};
}
inline Range at_least(double lo) {
  return {lo, std::numeric_limits<double>::infinity(), false, false};
}
inline Range non_negative() {
  return {0.0, std::numeric_limits<double>::infinity(), false, false};
}

class TableReader {
 public:
  TableReader(const toml::table& table, std::string section, std::string origin);

  std::optional<double> real(const std::string& key, Range range);
  double real(const std::string& key, Range range, double fallback);
  // A number in `range` or the string `word` itself; neither where the key is absent.
  struct NumberOrWord {
    std::optional<double> number;
    bool word = false;
  };
  NumberOrWord real_or_word(const std::string& key, Range range, const std::string& word);
  std::optional<std::int64_t> integer(const std::string& key, Range range);
  std::int64_t integer(const std::string& key, Range range, std::int64_t fallback);
  std::optional<std::string> string(const std::string& key);
  std::optional<bool> boolean(const std::string& key);
  // A sub-table, or an inline table; nullptr when absent.
  const toml::table* table(const std::string& key);

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  // Throws if the table holds a key nobody asked for.
  void reject_unknown_keys() const;
  // Takes `keys` as asked for and throws at once if the table holds any other: for a table whose
  // keys are all known up front, so that a misspelt one is named before a missing one is.
  void accept_only(const std::vector<std::string>& keys);

 private:
  const toml::node* lookup(const std::string& key);
  std::string where(const toml::node* node) const;

  const toml::table& table_;
  std::string section_;
  std::string origin_;
  std::vector<std::string> known_;
};

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace granular::scene
