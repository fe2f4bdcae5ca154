#ifndef CHECKOUT_BARCODE_RETAIL_PARTIAL_H_
#define CHECKOUT_BARCODE_RETAIL_PARTIAL_H_

#include <opencv2/core.hpp>

#include <string>

#include "raw_read.h"

namespace checkout::barcode_retail {

/// Modules (narrowest element widths) a symbol of this kind spans between its
/// outer guard edges, for the symbologies the partial-symbol test covers:
/// EAN-13/UPC-A 95, EAN-8 67, UPC-E 51, DataBar (omni) 96, DataBar Limited 73
/// (first bar to last), ITF with n digits
/// 9n + 9 (wide = 3 narrow; ITF-14 135). 0 for the others (DataBar Expanded,
/// Code 128: self-delimiting, variable length, their own structure checks).
int symbol_modules(const std::string& symbology, size_t digits);

/// How far the bars around a read extend, measured on one scan line.
struct BarRun {
  double decoded0 = 0, decoded1 = 0;  ///< the read's extent along the scan, px from the centre
  double bars0 = 0, bars1 = 0;        ///< where the bars around it end (a gap of quiet zone)
  double module_px = 0;               ///< decoded length / symbol_modules
  bool partial = false;               ///< bars continue past the decoded extent
  /// Past a gap after either end (a finger, a sticker) at most kOccluderModules
  /// wide, bars resume: kResumeEdges edges closer than kQuietModules apart.
  bool resumes = false;
};

/// Bars past the ends of a read: the read covers only part of a longer symbol
/// (a UPC-E decoded inside a UPC-A's bars, a short scan of an ITF, a truncated
/// EAN) whatever its check digit says.
///
/// Samples the grey profile along `theta` (rad, the scan direction) through
/// `centre`, averaged over a thin band across; edges are mid-level crossings
/// (with hysteresis) of the contrast inside the decoded extent [a0, a1]
/// (px along theta from the centre). The module is the larger of the decoded
/// length / `modules` and the lower quartile of the element widths inside.
/// From the decoded extent outwards the bars continue while edges follow each
/// other closer than kQuietModules modules; the read is partial when they
/// continue more than kOverhangModules modules past either end with
/// kOverhangEdges edges there (the image border is not bars).
/// @pre gray is CV_8UC1; a1 > a0; modules > 0.
BarRun measure_bar_run(const cv::Mat& gray, Point centre, double theta, double a0, double a1,
                       int modules);

/// A gap of this many modules without an edge ends the bars (EAN's widest
/// element is 4 modules; quiet zones are >= 7, the add-on gap 7-12).
inline constexpr double kQuietModules = 5.5;
/// Bars continuing this far past a decoded end, with at least kOverhangEdges
/// edges there, make the read partial. (A UPC-E inside a UPC-A leaves 44
/// modules of bars, an EAN-8 inside an EAN-13 28; decoders' outlines end up to
/// ~4 modules short of the guards, and quiet zones carry printed marks.)
inline constexpr double kOverhangModules = 8.0;
inline constexpr int kOverhangEdges = 4;
/// Bars resuming within this many modules past the end of a read's bars are
/// the same symbol's behind an occluder (a finger is 10-35 ITF modules wide),
/// when there are at least kResumeEdges of them (5 bars; a printed digit beside
/// the quiet zone has 2-4).
inline constexpr double kOccluderModules = 35.0;
inline constexpr int kResumeEdges = 10;

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_PARTIAL_H_
