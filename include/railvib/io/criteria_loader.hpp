// Criteria files (issue 19): the tables of the assessment standards as TOML, one file
// per standard, each with its source cited. Built-in: presets/criteria/{ns8176,
// din4150-2, din4150-3, fta}.toml, compiled into the binary. A user's file (same
// schema, its `standard` key says which table it replaces) is given by path.
//
// Schema (every file): kind = "criteria", standard = "ns8176" | "din4150-2" |
// "din4150-3" | "fta", source = "<standard, edition, table>", then
//   ns8176:    [[class]] name, max_v_w95_m_per_s
//   din4150-2: cycle_s, cycle_maximum_floor_m_per_s, day_assessment_time_s,
//              night_assessment_time_s, [[category]] name, description (optional),
//              {day,night}_{lower,upper,mean}_m_per_s (A_u, A_o, A_r)
//   din4150-3: interpolation = "linear" | "log-frequency", [[building]] name,
//              description (optional), freq_hz = [...], guideline_m_per_s = [...]
//   fta:       [[category]] name, description (optional), frequent_vdb,
//              occasional_vdb, infrequent_vdb
// Loading is strict: a missing or unknown key is an error naming the file and the key;
// a value out of range names the key, the value and the allowed range.
#pragma once

#include <string>
#include <vector>

#include "railvib/assessment/criterion.hpp"

namespace railvib::io {

/// Parses one criteria file's text into `set`, replacing the table of its standard.
/// @param display names the file in messages. @returns the standard it held.
/// @throws ConfigError (file, key, value, allowed range).
assessment::Standard ParseCriteriaInto(const std::string& text, const std::string& display,
                                       assessment::CriteriaSet& set);

/// True if `path` is an existing TOML file whose `kind` is "criteria" (for `preset
/// check`). @throws ConfigError for a TOML syntax error.
bool IsCriteriaFile(const std::string& path);

/// The built-in tables, then each of `files` (paths) replacing its standard's table.
/// @throws ConfigError for an unreadable or invalid file, or two files of one standard.
assessment::CriteriaSet LoadCriteria(const std::vector<std::string>& files = {});

}  // namespace railvib::io
