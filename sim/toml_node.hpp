#pragma once
/// What the scene and study parsers say about a TOML node in their
/// messages: its line in the file and the kind of value it holds
/// ("expected a number, got a string").

#include <toml++/toml.h>

namespace uavform {

/// The 1-based line where the node starts in its file.
inline int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

/// The node's kind with its article, for messages: "a table", "an integer".
inline const char* TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

}  // namespace uavform
