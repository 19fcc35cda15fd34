#pragma once
// Names that come from input files (a scenario's `name`, a manifest's episode files, a
// results file's model file) and end up in paths: one rule, one check, used by every reader,
// so that a name from a file always stays one component of a path inside the folder it is
// meant for — never an absolute path, never "..", never a separator.
//
// A plain name is 1 to kMaxNameLength characters of ASCII letters, digits, '.', '_', '-', '+'
// and inner spaces; it starts with a letter, a digit or '_' (so never ".", "..", a hidden
// file or something a tool reads as an option) and does not end with a space. Commas,
// colons and semicolons are out too: SUMO reads them as list separators and host:port.

#include <string>
#include <string_view>

namespace alvinn {

// Longest plain name [characters].
inline constexpr std::size_t kMaxNameLength = 100;

// Why `name` is not a plain name ("" when it is one), a phrase for messages such as
// "contains '/'" or "is empty".
std::string name_problem(std::string_view name);

// True when `name` is a plain name.
inline bool is_plain_name(std::string_view name) { return name_problem(name).empty(); }

// "" for a plain name, else the sentence problems use: "WHAT 'NAME' is not a plain name: it
// PROBLEM (the rule)"; `what` says which name it is ("scenario name", "episode file").
std::string plain_name_message(std::string_view name, const std::string& what);

// Throws alvinn::Error(source, plain_name_message(name, what)) unless `name` is plain.
void check_plain_name(std::string_view name, const std::string& what, const std::string& source);

// `text` made into a plain name: every character outside the rule becomes '_', a leading
// character that may not start one gets a '_' before it, and the result is cut to
// kMaxNameLength ("_" for empty text). For names derived from a user's file name.
std::string plain_name_from(std::string_view text);

}  // namespace alvinn
