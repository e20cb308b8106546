// ImageList: reads what cv::FileStorage writes for a list of file names (XML and YAML) to the same
// names OpenCV reads, and refuses every other shape with its line.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim_io/stereo_tools/ImageList.hpp"

using slipnav::ground::parse_image_list;

namespace {

const std::vector<std::string> kNames = {"left01.jpg", "right01.jpg", "a dir/left 2.png", "/abs/right-2.png",
                                         "x_y.z.tif", "L3"};

std::string written_by_opencv(const char* extension) {
  cv::FileStorage fs(std::string("list") + extension,
                     cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "imagelist" << kNames;
  return fs.releaseAndGetString();
}

std::vector<std::string> read_by_opencv(const std::string& text) {
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  std::vector<std::string> names;
  for (const auto& it : fs.getFirstTopLevelNode()) names.push_back(static_cast<std::string>(it));
  return names;
}

std::string refusal(const std::string& text) {
  std::vector<std::string> names{"stale"};
  std::string why;
  EXPECT_FALSE(parse_image_list(text, &names, &why)) << text;
  EXPECT_TRUE(names.empty());
  return why;
}

}  // namespace

TEST(ImageList, ReadsWhatOpenCvWritesAsOpenCvReadsIt) {
  for (const char* ext : {".xml", ".yml"}) {
    const std::string text = written_by_opencv(ext);
    std::vector<std::string> names;
    std::string why;
    ASSERT_TRUE(parse_image_list(text, &names, &why)) << why << "\n" << text;
    EXPECT_EQ(names, kNames) << text;
    EXPECT_EQ(names, read_by_opencv(text)) << text;
  }
}

TEST(ImageList, ReadsTheSampleShapeBareAndQuoted) {
  const std::string sample =
      "<?xml version=\"1.0\"?>\n<opencv_storage>\n<imagelist>\n\"left01.jpg\"\n\"right01.jpg\" left02.jpg\r\n"
      "right02.jpg</imagelist>\n</opencv_storage>\n";
  std::vector<std::string> names;
  std::string why;
  ASSERT_TRUE(parse_image_list(sample, &names, &why)) << why;
  EXPECT_EQ(names, (std::vector<std::string>{"left01.jpg", "right01.jpg", "left02.jpg", "right02.jpg"}));
  EXPECT_EQ(names, read_by_opencv(sample));
  const std::string yaml = "%YAML:1.0\n---\nimagelist:\n   - left01.jpg\n   - \"right01.jpg\"\n";
  ASSERT_TRUE(parse_image_list(yaml, &names, &why)) << why;
  EXPECT_EQ(names, (std::vector<std::string>{"left01.jpg", "right01.jpg"}));
  EXPECT_EQ(names, read_by_opencv(yaml));
}

TEST(ImageList, RefusesEveryOtherShapeNamingItsLine) {
  const std::string xml_head = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<imagelist>\n";
  EXPECT_EQ(refusal(xml_head + "\"left01.jpg\n</imagelist>\n</opencv_storage>\n"),
            "line 4: a quoted name without its closing quote");
  EXPECT_EQ(refusal(xml_head + "a.jpg\n</imagelist>\n"), "line 6: expected </opencv_storage> after </imagelist>");
  EXPECT_EQ(refusal(xml_head + "a.jpg\n"), "line 5: <imagelist> is not closed");
  EXPECT_EQ(refusal(xml_head + "<x>a</x></imagelist></opencv_storage>"),
            "line 4: an element inside <imagelist>: a list holds file names only");
  EXPECT_EQ(refusal(xml_head + "a.jpg</other></opencv_storage>"), "line 4: </other> closes <imagelist>");
  EXPECT_EQ(refusal(xml_head + "a&amp;b.jpg</imagelist></opencv_storage>"),
            "line 4: a character XML would escape in a bare name");
  EXPECT_EQ(refusal(xml_head + "\"\"</imagelist></opencv_storage>"), "line 4: an empty file name");
  EXPECT_EQ(refusal(xml_head + "\"a.jpg\"\"b.jpg\"</imagelist></opencv_storage>"), "line 4: no space after a quoted name");
  EXPECT_EQ(refusal(xml_head + "\"rig\tht02.jpg\"</imagelist></opencv_storage>"), "line 4: a tab in a file name");
  EXPECT_EQ(refusal(xml_head + "right01.j'g</imagelist></opencv_storage>"),  // OpenCV: "Literal ' or > are not allowed"
            "line 4: a character XML would escape in a bare name");
  EXPECT_EQ(refusal(xml_head + "\"a&amp;b\"</imagelist></opencv_storage>"), "line 4: a character XML would escape in a quoted name");
  EXPECT_EQ(refusal(xml_head + "a.jpg</imagelist></opencv_storage>\n<more/>"), "line 5: text after </opencv_storage>");
  EXPECT_EQ(refusal(xml_head + "a\x01.jpg</imagelist></opencv_storage>"), "line 4: a byte that is not printable ASCII");
  EXPECT_EQ(refusal("<?xml version=\"1.0\"?>\n<opencv_storage>\n</opencv_storage>"), "line 3: expected the list's element");
  EXPECT_EQ(refusal("<opencv_storage><l>g</l></opencv_storage>"),
            "line 1: expected OpenCV's XML declaration <?xml version=\"1.0\"?>");
  EXPECT_EQ(refusal("left01.jpg right01.jpg"), "line 1: neither XML ('<' first) nor YAML ('%YAML' first)");
  EXPECT_EQ(refusal("\n" + xml_head + "a.jpg</imagelist></opencv_storage>"),
            "line 1: neither XML ('<' first) nor YAML ('%YAML' first)");
  EXPECT_EQ(refusal("<?xml version=\"1.0\"1.?>\n<opencv_storage><l>a</l></opencv_storage>"),
            "line 1: expected OpenCV's XML declaration <?xml version=\"1.0\"?>");
  EXPECT_EQ(refusal(""), "line 1: neither XML ('<' first) nor YAML ('%YAML' first)");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n  - a.jpg\n   - b.jpg\n"), "line 4: expected '- file name' at the list's indent");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n  - a.jpg\nb\n"), "line 4: expected '- file name' at the list's indent");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n   - a.jpg\n L - b.jpg\n"),  // fuzz_image_list's first finding
            "line 4: expected '- file name' at the list's indent");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist: [a.jpg]\n"), "line 2: expected the list's key alone on its line ('name:')");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n  - a.jpg # left\n"), "line 3: a bare name YAML would read otherwise: quote it");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n  - \"a\\\"b\"\n"), "line 3: a quote or backslash inside a quoted name");
  EXPECT_EQ(refusal("%YAML:1.0\nimagelist:\n  - a.jpg\n  - 0\n"), "line 4: a bare name YAML would read otherwise: quote it");
  EXPECT_EQ(refusal(xml_head + "01.jpg</imagelist></opencv_storage>"), "line 4: a bare name OpenCV would read otherwise: quote it");
  EXPECT_EQ(refusal("%YAML:1.0\n"), "line 2: no list");
  EXPECT_EQ(refusal("%YAML:1.1\nimage:\n   - lmf\n   - ?m\n"), "line 4: a bare name YAML would read otherwise: quote it");
  EXPECT_EQ(refusal("%YAML:1.0\n---\nm:\t\n   - m1\n"), "line 3: a tab: YAML forbids them");
  EXPECT_EQ(refusal("%YAML:1.0\n---\n---\nimage:\n   - t\n"), "line 3: expected the list's key alone on its line ('name:')");
  EXPECT_EQ(refusal("%YAML:1.\nimage:\n- a.jpg\n"), "line 3: list items must be indented under their key");
  EXPECT_EQ(refusal("%YAML:1.0\n---\n2mige:\n   - a.jpg\n"), "line 3: expected the list's key alone on its line ('name:')");
  EXPECT_EQ(refusal("%YAML:1.0\nl:\n   - ~~\n"), "line 3: a bare name YAML would read otherwise: quote it");
  EXPECT_EQ(refusal("<?xml version=\"1.0\"?><opencv_storage><2l>a</2l></opencv_storage>"), "line 1: expected the list's element");
  EXPECT_EQ(refusal("%YAML:1.0\nimage:\n   - left  \r\r-\nleft0\r\n"), "line 3: a carriage return that does not end a line");
  EXPECT_EQ(refusal("%YAML:1.0\n---\nimagt:\n   "), "line 4: the list holds no names");
  EXPECT_EQ(refusal(xml_head + "</imagelist></opencv_storage>"), "line 4: the list holds no names");
  EXPECT_EQ(refusal("%JSON\nimagelist:\n"), "line 1: expected %YAML:1.0");
}

TEST(ImageList, BoundsTheNamesAndTheText) {
  std::string many = "<?xml version=\"1.0\"?><opencv_storage><l>";
  for (std::size_t i = 0; i <= slipnav::ground::kImageListMaxNames; ++i) many += "a ";
  many += "</l></opencv_storage>";
  EXPECT_EQ(refusal(many), "line 1: more than 4096 names");
  const std::string long_name = "<?xml version=\"1.0\"?><opencv_storage><l>" + std::string(slipnav::ground::kImageListMaxNameChars + 1, 'a') +
                                "</l></opencv_storage>";
  EXPECT_EQ(refusal(long_name), "line 1: a file name longer than 1024");
  EXPECT_EQ(refusal(std::string(slipnav::ground::kImageListMaxBytes + 1, ' ')), "line 1: more than 1048576 bytes");
}
