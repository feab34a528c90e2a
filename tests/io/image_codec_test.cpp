// The private io/image_codec.hpp: libpng and libjpeg-turbo against OpenCV's imgcodecs, which
// the library used before (the test links imgcodecs to cross-check).
#include "image_codec.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

namespace forsense3d::detail {
namespace {

std::string Encoded(const std::string& ext, const cv::Mat& m, const std::vector<int>& params = {}) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes, params));
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat Random(int rows, int cols, int type, uint32_t seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 65536 : 256);
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImageCodec, SixteenBitDepthPngsDecodeToTheSameCodesAsOpenCv) {
  const cv::Mat depth = Random(48, 64, CV_16UC1, 7);
  for (int level : {0, 3, 9}) {
    const std::string png = Encoded(".png", depth, {cv::IMWRITE_PNG_COMPRESSION, level});
    const cv::Mat ours = DecodeImage(png, DecodeAs::kUnchanged);
    EXPECT_TRUE(Same(ours, depth)) << level;
    EXPECT_TRUE(
        Same(ours,
             cv::imdecode(
                 cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data())),
                 cv::IMREAD_UNCHANGED)));
  }
}

/// `m` (CV_16UC1) as an Adam7-interlaced PNG, which cv::imencode does not write.
std::string InterlacedPng16(const cv::Mat& m) {
  // Everything with a destructor made before setjmp (libpng's errors longjmp back to it).
  std::string out;
  std::vector<png_bytep> rows(static_cast<size_t>(m.rows));
  for (int v = 0; v < m.rows; ++v)
    rows[static_cast<size_t>(v)] = const_cast<png_bytep>(m.ptr<png_byte>(v));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return "";
  }
  png_set_write_fn(
      png,
      &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), n);
      },
      nullptr);
  png_set_IHDR(png,
               info,
               static_cast<png_uint_32>(m.cols),
               static_cast<png_uint_32>(m.rows),
               16,
               PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_ADAM7,
               PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  png_set_swap(png);  // PNG is big-endian
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

TEST(ImageCodec, DepthPngsDecodeRowByRowToTheScaledCodes) {
  const cv::Mat depth = Random(37, 53, CV_16UC1, 13);
  const float scale = 0.001f;
  std::vector<float> expected(depth.total());
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      expected[static_cast<size_t>(v * depth.cols + u)] =
          static_cast<float>(depth.at<uint16_t>(v, u)) * scale;
  const std::string interlaced = InterlacedPng16(depth);
  ASSERT_FALSE(interlaced.empty());
  ASSERT_TRUE(Same(DecodeImage(interlaced, DecodeAs::kUnchanged), depth));
  for (const std::string& png : {Encoded(".png", depth),
                                 Encoded(".png", depth, {cv::IMWRITE_PNG_COMPRESSION, 9}),
                                 interlaced}) {
    std::vector<float> out(depth.total(), -1.0f);
    ASSERT_TRUE(DecodeGrey16Png(png, depth.cols, depth.rows, scale, out.data()));
    EXPECT_EQ(out, expected);
  }
  // Another size, another kind of image, or damaged data: refused.
  const std::string png = Encoded(".png", depth);
  std::vector<float> out(depth.total() + 100);
  EXPECT_FALSE(DecodeGrey16Png(png, depth.cols + 1, depth.rows, scale, out.data()));
  EXPECT_FALSE(DecodeGrey16Png(png, depth.cols, depth.rows - 1, scale, out.data()));
  EXPECT_FALSE(DecodeGrey16Png(
      Encoded(".png", Random(37, 53, CV_8UC1, 1)), depth.cols, depth.rows, scale, out.data()));
  EXPECT_FALSE(DecodeGrey16Png(png.substr(0, png.size() / 2), 53, 37, scale, out.data()));
  std::string flipped = png;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x55);
  EXPECT_FALSE(DecodeGrey16Png(flipped, 53, 37, scale, out.data()));
  EXPECT_FALSE(DecodeGrey16Png("", 53, 37, scale, out.data()));
}

TEST(ImageCodec, EncodedPngsRoundTripAndOpenCvReadsThem) {
  for (int type : {CV_8UC1, CV_16UC1, CV_8UC3}) {
    const cv::Mat m = Random(31, 45, type, 11);
    for (int level : {-1, 3}) {
      std::string png;
      ASSERT_TRUE(EncodePng(m, level, &png));
      const DecodeAs as = type == CV_8UC3 ? DecodeAs::kBgr : DecodeAs::kUnchanged;
      EXPECT_TRUE(Same(DecodeImage(png, as), m)) << type << " " << level;
      const cv::Mat theirs = cv::imdecode(
          cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, png.data()), cv::IMREAD_UNCHANGED);
      EXPECT_TRUE(Same(theirs, m)) << type << " " << level;
    }
  }
  std::string png;
  EXPECT_FALSE(EncodePng(cv::Mat(4, 4, CV_32FC1), -1, &png));
}

TEST(ImageCodec, ColourDecodingMatchesOpenCvForGreyPalette16BitAndAlphaPngs) {
  const cv::Mat grey = Random(20, 30, CV_8UC1, 3);
  const cv::Mat grey16 = Random(20, 30, CV_16UC1, 4);
  cv::Mat bgra = Random(20, 30, CV_8UC4, 5);
  for (const cv::Mat& m : {grey, grey16, bgra}) {
    const std::string png = Encoded(".png", m);
    const cv::Mat ours = DecodeImage(png, DecodeAs::kBgr);
    const cv::Mat theirs = cv::imdecode(
        cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data())),
        cv::IMREAD_COLOR);
    EXPECT_TRUE(Same(ours, theirs)) << m.type();
  }
  // A greyscale PNG asked for unchanged stays one channel; a colour one comes back B, G, R.
  EXPECT_EQ(DecodeImage(Encoded(".png", grey), DecodeAs::kUnchanged).type(), CV_8UC1);
  EXPECT_EQ(DecodeImage(Encoded(".png", bgra), DecodeAs::kUnchanged).type(), CV_8UC3);
}

TEST(ImageCodec, JpegsDecodeToOpenCvsPixelsAndOursAreReadByIt) {
  cv::Mat bgr(40, 56, CV_8UC3);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uint8_t>(u * 4),
                                          static_cast<uint8_t>(v * 6),
                                          static_cast<uint8_t>(128 + u - v));
  const std::string jpg = Encoded(".jpg", bgr);
  const cv::Mat theirs =
      cv::imdecode(cv::Mat(1, static_cast<int>(jpg.size()), CV_8UC1, const_cast<char*>(jpg.data())),
                   cv::IMREAD_COLOR);
  EXPECT_TRUE(Same(DecodeImage(jpg, DecodeAs::kBgr), theirs));
  // A greyscale JPEG comes back as three equal channels.
  cv::Mat grey;
  cv::extractChannel(bgr, grey, 1);
  const cv::Mat g = DecodeImage(Encoded(".jpg", grey), DecodeAs::kBgr);
  ASSERT_EQ(g.type(), CV_8UC3);
  std::string ours;
  ASSERT_TRUE(EncodeJpeg(bgr, 95, &ours));
  EXPECT_EQ(ours, jpg) << "the same encoder and settings as cv::imencode's";
  const cv::Mat back = DecodeImage(ours, DecodeAs::kBgr);
  EXPECT_LT(cv::norm(back, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3), 3.0);
}

TEST(ImageCodec, DamagedOrForeignBytesDecodeToNothing) {
  const std::string png = Encoded(".png", Random(16, 16, CV_16UC1, 9));
  const std::string jpg = Encoded(".jpg", Random(16, 16, CV_8UC3, 9));
  EXPECT_TRUE(DecodeImage("", DecodeAs::kBgr).empty());
  EXPECT_TRUE(DecodeImage("GIF89a....", DecodeAs::kBgr).empty());
  // Cut short anywhere (a JPEG too, which libjpeg itself would fill with grey).
  for (const std::string* bytes : {&png, &jpg})
    for (size_t n : {size_t{8}, size_t{30}, bytes->size() / 2, bytes->size() - 13})
      EXPECT_TRUE(DecodeImage(bytes->substr(0, n), DecodeAs::kUnchanged).empty())
          << (bytes == &png ? "PNG" : "JPEG") << " cut to " << n << " bytes";
  std::string flipped = png;  // a byte of the image data changed: the CRC no longer matches
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x55);
  EXPECT_TRUE(DecodeImage(flipped, DecodeAs::kUnchanged).empty());
  std::mt19937 rng(5);  // random bytes after a PNG signature
  std::string noise = png.substr(0, 33);
  for (int i = 0; i < 2000; ++i) noise.push_back(static_cast<char>(rng()));
  EXPECT_TRUE(DecodeImage(noise, DecodeAs::kUnchanged).empty());
}

TEST(ImageCodec, WriteImageFileChoosesTheFormatByExtension) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "forsense3d-codec";
  std::filesystem::create_directories(dir);
  const cv::Mat bgr = Random(12, 18, CV_8UC3, 2);
  ASSERT_TRUE(WriteImageFile((dir / "a.png").string(), bgr));
  ASSERT_TRUE(WriteImageFile((dir / "a.JPG").string(), bgr));
  EXPECT_TRUE(Same(cv::imread((dir / "a.png").string(), cv::IMREAD_UNCHANGED), bgr));
  EXPECT_EQ(cv::imread((dir / "a.JPG").string(), cv::IMREAD_UNCHANGED).type(), CV_8UC3);
  EXPECT_FALSE(WriteImageFile((dir / "a.bmp").string(), bgr));
  EXPECT_FALSE(WriteImageFile((dir / "no-such-folder" / "a.png").string(), bgr));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace forsense3d::detail
