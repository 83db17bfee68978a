// The keys of a settings struct, declared once: the TOML key, the member it sets, its range or
// words, its unit and a line of help. The default is the struct's own (the member's initialiser,
// read from a default-constructed struct), so it is written nowhere else.
//
// From one declaration come the scene reader (engine/io/scene_toml.cpp), the checks of a struct
// a program fills in code (validate, which throws InputError naming the key, value and range),
// the settings echoed in summary.json, the word of an enum in messages, and the README's key
// tables (`mpstopo keys`; a test holds the README to them).
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/model/errors.h"

namespace mpstopo {

// The numbers a key accepts: lo to hi, each bound open or closed; `whole` for a count.
struct ValueRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool whole = false;

  static ValueRange positive() { return {0, std::numeric_limits<double>::infinity(), true, false, false}; }
  static ValueRange at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false, false};
  }
  static ValueRange open(double lo, double hi) { return {lo, hi, true, true, false}; }
  static ValueRange open_closed(double lo, double hi) { return {lo, hi, true, false, false}; }
  static ValueRange closed_open(double lo, double hi) { return {lo, hi, false, true, false}; }
  static ValueRange closed(double lo, double hi) { return {lo, hi, false, false, false}; }
  static ValueRange counts(double lo, double hi = std::numeric_limits<double>::infinity()) {
    return {lo, hi, false, false, true};
  }

  bool holds(double v) const {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return !whole || std::floor(v) == v;
  }
};

// A number as a scene would write it, the shortest text that reads back the same: whole numbers
// below 10^7 in digits ("200", "1000000"), others as std::to_chars writes them with the exponent
// unpadded ("0.02", "1e-6", "1e15").
inline std::string shortest_number(double v) {
  char buf[40];
  if (std::floor(v) == v && std::abs(v) < 1e7) {
    const auto end = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(v)).ptr;
    return std::string(buf, end);
  }
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  std::string text(buf, end);
  if (const std::size_t e = text.find('e'); e != std::string::npos) {
    std::size_t digits = e + 1;
    if (text[digits] == '+')
      text.erase(digits, 1);
    else if (text[digits] == '-')
      ++digits;
    while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
  }
  return text;
}

// One key of a settings struct S. A key of words stores its enum as the int of the value.
template <class S>
struct SettingKey {
  std::string key;
  std::string unit;                                // SI unit of the number ("Pa", "m", "s"), or ""
  std::string help;                                // one line: what it sets
  std::vector<std::pair<std::string, int>> words;  // empty: a number
  ValueRange range;
  bool required = false;  // no default: the scene must give it
  // The README's default when it is not the struct's value (a default computed from the domain).
  std::string default_text;
  // A value the struct may hold although a scene cannot write it: the sentinel of a computed
  // default.
  std::optional<double> sentinel;
  std::function<double(const S&)> get;
  std::function<void(S&, double)> set;

  bool is_words() const { return !words.empty(); }

  // What the key accepts, as the messages and the README say it.
  std::string expected() const {
    std::string text;
    if (is_words()) {
      for (const auto& [word, value] : words) text += (text.empty() ? "one of \"" : " | \"") + word + '"';
      return text;
    }
    const bool lo = std::isfinite(range.lo), hi = std::isfinite(range.hi);
    const std::string kind = range.whole ? "a whole number" : "a number";
    if (range.whole && lo && hi)
      text = kind + " from " + shortest_number(range.lo) + " to " + shortest_number(range.hi);
    else if (lo && hi)
      text = kind + " in " + (range.lo_open ? "(" : "[") + shortest_number(range.lo) + ", " +
             shortest_number(range.hi) + (range.hi_open ? ")" : "]");
    else if (lo && range.lo == 0 && range.lo_open && !range.whole)
      text = "a positive number";
    else if (lo)
      text = kind + (range.lo_open ? " > " : " >= ") + shortest_number(range.lo);
    else
      text = kind;
    return unit.empty() ? text : text + " (" + unit + ")";
  }

  // The value as a scene would write it: a word in quotes, or the number.
  std::string text_of(double v) const {
    for (const auto& [word, value] : words)
      if (value == int(v)) return '"' + word + '"';
    return shortest_number(v);
  }

  std::string default_shown() const {
    if (required) return "required";
    if (!default_text.empty()) return default_text;
    return text_of(get(S{}));
  }

  bool accepts(double v) const {
    if (sentinel && v == *sentinel) return true;
    if (is_words())
      return std::any_of(words.begin(), words.end(), [&](const auto& w) { return w.second == int(v); });
    return range.holds(v);
  }
};

// The keys of one TOML table, in the order the README lists them.
template <class S>
struct SettingsSchema {
  std::string table;  // "solver": messages say "[solver] key"
  std::vector<SettingKey<S>> keys;

  const SettingKey<S>* find(const std::string& key) const {
    for (const auto& k : keys)
      if (k.key == key) return &k;
    return nullptr;
  }

  // The word a scene writes for an enum value of a key of words ("finite" for Kinematics::finite).
  std::string word(const std::string& key, int value) const {
    if (const SettingKey<S>* k = find(key))
      for (const auto& [word, v] : k->words)
        if (v == value) return word;
    return "?";
  }

  // Throws InputError naming the table, key, value and range of the first key out of range.
  void validate(const S& s) const {
    for (const auto& k : keys) {
      const double v = k.get(s);
      if (!k.accepts(v))
        // A key of words out of range holds no word: its number is shown.
        throw InputError("[" + table + "] " + k.key + " = " + shortest_number(v) + ": expected " +
                         k.expected());
    }
  }

  // The keys of an inner struct as keys of this one (the rule's keys in [optimize]). A key
  // already declared is written to both members (kinematics, read by the static and the
  // dynamic solver).
  template <class Inner>
  void include(const SettingsSchema<Inner>& inner, Inner S::*member) {
    for (const SettingKey<Inner>& k : inner.keys) {
      SettingKey<S> lifted;
      lifted.key = k.key, lifted.unit = k.unit, lifted.help = k.help, lifted.words = k.words;
      lifted.range = k.range, lifted.required = k.required, lifted.default_text = k.default_text;
      lifted.sentinel = k.sentinel;
      lifted.get = [get = k.get, member](const S& s) { return get(s.*member); };
      lifted.set = [set = k.set, member](S& s, double v) { set(s.*member, v); };
      if (SettingKey<S>* same = find_mutable(k.key))
        same->set = [first = same->set, second = lifted.set](S& s, double v) { first(s, v), second(s, v); };
      else
        keys.push_back(std::move(lifted));
    }
  }

 private:
  SettingKey<S>* find_mutable(const std::string& key) { return const_cast<SettingKey<S>*>(find(key)); }
};

// A key of numbers stored in `member` (double, int, long long).
template <class S, class M>
SettingKey<S> number_key(std::string key, M S::*member, ValueRange range, std::string unit,
                         std::string help) {
  SettingKey<S> k;
  k.key = std::move(key), k.unit = std::move(unit), k.help = std::move(help), k.range = range;
  k.get = [member](const S& s) { return double(s.*member); };
  k.set = [member](S& s, double v) { s.*member = static_cast<M>(v); };
  return k;
}

// A key of words for the enum in `member`.
template <class S, class E>
SettingKey<S> word_key(std::string key, E S::*member, const std::vector<std::pair<std::string, E>>& words,
                       std::string help) {
  SettingKey<S> k;
  k.key = std::move(key), k.help = std::move(help);
  for (const auto& [word, value] : words) k.words.push_back({word, int(value)});
  k.get = [member](const S& s) { return double(int(s.*member)); };
  k.set = [member](S& s, double v) { s.*member = static_cast<E>(int(v)); };
  return k;
}

template <class S>
SettingKey<S> required(SettingKey<S> k) {
  k.required = true;
  return k;
}

// The README's table of a schema's keys (markdown).
template <class S>
std::string markdown_table(const SettingsSchema<S>& schema) {
  std::string out =
      "| `[" + schema.table + "]` key | default | accepted | what it sets |\n|---|---|---|---|\n";
  // A bar inside a cell ends it in markdown: the words' "a" | "b" is written \|.
  const auto cell = [](std::string text) {
    for (std::size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
      text.replace(at, 1, "\\|");
    return text;
  };
  for (const auto& k : schema.keys)
    out += "| `" + k.key + "` | " + cell(k.default_shown()) + " | " + cell(k.expected()) + " | " +
           cell(k.help) + " |\n";
  return out;
}

}  // namespace mpstopo
