#pragma once
// Internal to figures/: the text helpers the run report and the study
// report share (number formatting, HTML escaping, the page head, shell
// quoting).

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace uavform::figures::detail {

inline std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

inline std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

// The start of a self-contained HTML page (no external resources).
inline std::string HtmlHead(const std::string& title) {
  return "<!doctype html>\n<html lang=en><meta charset=utf-8><title>" + Html(title) + "</title>\n"
         "<style>body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1100px;margin:2em auto;color:#222}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}"
         "th{background:#f3f3f5}img{max-width:100%;border:1px solid #eee;margin:0.5em 0}code,pre{background:#f6f6f8}</style>\n";
}

// A command line as shell text: arguments quoted where the shell would
// split or expand them.
inline std::string ShellCommand(const std::vector<std::string>& args) {
  std::string out;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (i == 0 && std::filesystem::path(a).filename() == "uavform") a = "uavform";
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=/.,:@%") == std::string::npos;
    if (!out.empty()) out += ' ';
    if (plain) {
      out += a;
    } else {
      out += '\'';
      for (char c : a) {
        if (c == '\'') out += "'\\''";
        else out += c;
      }
      out += '\'';
    }
  }
  return out;
}

}  // namespace uavform::figures::detail
