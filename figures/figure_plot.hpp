#pragma once
/// @file figure_plot.hpp
/// Draws a Figure with PLplot's cairo drivers: PNG (pngcairo), SVG
/// (svgcairo) and PDF (pdfcairo). Panels stack vertically and share the time
/// axis; legends sit outside the plot on the right. PLplot was chosen over
/// MathGL: both are maintained and packaged in Debian, but PLplot's cairo
/// drivers give anti-aliased raster and true vector output from one code
/// path, log axes and legends are built in, and it pulls fewer packages
/// (48 against 57 for libmgl-dev, which brings MPI and HDF).

#include <filesystem>
#include <string>
#include <vector>

#include "figures/figure_data.hpp"

namespace uavform::figures {

enum class Format { kPng, kSvg, kPdf };
Format ParseFormat(const std::string& s);  ///< png, svg or pdf; throws BadInput otherwise
const char* Extension(Format f);

/// Most lines a legend shows; a figure with more labelled series lists the
/// first kMaxLegendLines - 1 and a last line "... N series in all".
inline constexpr int kMaxLegendLines = 14;

/// The legend's lines: the labels of the first panel's series (the panels of
/// a figure share their series), capped as above. Empty without a legend.
std::vector<std::string> LegendLines(const Figure& f);

struct PlotOptions {
  int png_width = 1500, png_height = 1000;     ///< pixels
  int vector_width = 540, vector_height = 360;  ///< points (7.5 in x 5 in)
};

/// Writes dir/<figure.name>.<ext> for each format (temporary file, then
/// rename). Throws std::runtime_error with PLplot's message on failure.
std::vector<std::filesystem::path> PlotFigure(const Figure& f, const std::filesystem::path& dir,
                                              const std::vector<Format>& formats, const PlotOptions& opt = {});

}  // namespace uavform::figures
