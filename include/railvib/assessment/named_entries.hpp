// The rows of the criterion tables (classes, categories, building types) are found by
// name: these helpers check the names of a table and look a row up, with the messages
// that name the key and list the accepted names.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "railvib/core/error.hpp"

namespace railvib::assessment {

/// Checks that `name` is not empty and not in `seen` (then adds it).
/// @param key e.g. "file.toml: category[2]". @throws ConfigError naming key.name.
inline void CheckEntryName(const std::string& name, const std::string& key, std::set<std::string>& seen) {
  if (name.empty()) throw ConfigError(key + ".name: empty");
  if (!seen.insert(name).second) throw ConfigError(key + ".name = \"" + name + "\": given twice");
}

/// Checks the rows of a table: at least one, names not empty and not repeated, then
/// `check(entry, key, index)` for each, with key "<where>: <table>[<index>]".
/// @throws ConfigError naming the key.
template <class Entry, class Check>
void ValidateEntries(const std::vector<Entry>& entries, const std::string& where, const std::string& table,
                     Check check) {
  if (entries.empty()) throw ConfigError(where + ": " + table + ": no " + table + " given");
  std::set<std::string> names;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::string key = where + ": " + table + "[";
    key.append(std::to_string(i)).append("]");
    CheckEntryName(entries[i].name, key, names);
    check(entries[i], key, i);
  }
}

/// The entry of `entries` (anything with a `name`) called `name`.
/// @param what e.g. "DIN 4150-2: unknown category", @param plural e.g. "categories".
/// @throws ConfigError "<what> '<name>': the <plural> are a, b, c".
template <class Entry>
const Entry& FindEntry(const std::vector<Entry>& entries, const std::string& name, const std::string& what,
                       const std::string& plural) {
  std::string list;
  for (const auto& e : entries) {
    if (e.name == name) return e;
    list += (list.empty() ? "" : ", ") + e.name;
  }
  throw ConfigError(what + " '" + name + "': the " + plural + " are " + list);
}

}  // namespace railvib::assessment
