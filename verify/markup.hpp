#pragma once
/// @file markup.hpp
/// Escaping text for the HTML report and the JUnit XML file.

#include <string>

namespace uavform::verify {

/// Text safe inside HTML or XML elements and quoted attributes: & < > " '
/// as entities; bytes that are not valid UTF-8 and control characters other
/// than tab and newline (not allowed in XML 1.0) become U+FFFD.
std::string EscapeMarkup(const std::string& s);

}  // namespace uavform::verify
