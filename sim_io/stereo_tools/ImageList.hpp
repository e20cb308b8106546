#pragma once
// The OpenCV image list `slipnav calibrate-stereo --list` reads (OpenCV's stereo calibration
// sample's stereo_calib.xml: left, right, left, right, ...), read by a strict parser of the two
// shapes cv::FileStorage writes for a sequence of strings, never by cv::FileStorage itself: its
// parser can spin forever on malformed text (fuzz_calibration found such a file for the
// calibration reader), and this is user input.
//  XML:  the declaration "<?xml version="1.0"?>" (OpenCV's, exactly: it tells OpenCV the syntax), <opencv_storage>, one element <name> holding the
//        file names separated by white space, each bare or in double quotes, </name>, </opencv_storage>.
//  YAML: a first line "%YAML:1.0" (or "%YAML 1.0"), an optional "---", "name:" alone on its line,
//        then one "- file" a line (bare or in double quotes), every item at the same indent.
// Printable ASCII (plus tab, CR, LF) only, at most kImageListMaxBytes, kImageListMaxNames names of
// at most kImageListMaxNameChars; a refusal names its line. Every loop is bounded by the text.
#include <cstddef>
#include <string>
#include <vector>

namespace slipnav::ground {

constexpr std::size_t kImageListMaxBytes = 1u << 20;
constexpr std::size_t kImageListMaxNames = 4096;
constexpr std::size_t kImageListMaxNameChars = 1024;

// The list's file names in order; false with `error` ("line N: why") on any other shape.
bool parse_image_list(const std::string& text, std::vector<std::string>* names, std::string* error);

}  // namespace slipnav::ground
