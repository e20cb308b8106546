// libFuzzer target: the OpenCV image list of `slipnav calibrate-stereo --list`
// (sim_io/stereo_tools ImageList: a strict parser of the XML and YAML shapes cv::FileStorage writes).
// Input: the list's text.
// Properties (a violation traps): no crash, UB or unbounded loop; a refusal names its line and
// leaves no names; an accepted list has 1..kImageListMaxNames non-empty names, and OpenCV's own
// parser reads exactly the same names from it (so the strict reader never reads a list otherwise
// than the format's reference does). Seeds (tests/fuzz/seeds/fuzz_image_list/): the OpenCV sample's
// stereo_calib.xml shape, what cv::FileStorage writes in XML and YAML, refused shapes.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim_io/stereo_tools/ImageList.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using slipnav::fuzz::check;

namespace {
std::vector<std::string> opencv_names(const std::string& text) {
  std::vector<std::string> names;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    check(fs.isOpened());
    const cv::FileNode list = fs.getFirstTopLevelNode();
    if (list.isString()) return {static_cast<std::string>(list)};  // OpenCV's XML: one name is a string
    check(list.isSeq());
    for (const auto& it : list) {
      check(it.isString());
      names.push_back(static_cast<std::string>(it));
    }
  } catch (const std::exception&) {
    check(false);  // ours accepted what OpenCV refuses
  }
  return names;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> names;
  std::string why;
  if (!slipnav::ground::parse_image_list(text, &names, &why)) {
    check(names.empty() && why.rfind("line ", 0) == 0);
    return 0;
  }
  check(!names.empty() && names.size() <= slipnav::ground::kImageListMaxNames);
  for (const std::string& n : names) check(!n.empty());
  check(opencv_names(text) == names);
  return 0;
}
