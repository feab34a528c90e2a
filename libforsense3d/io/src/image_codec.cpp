// PNG through libpng and JPEG through libjpeg-turbo (image_codec.hpp).
//
// Both libraries report errors by longjmp. Each function that calls setjmp holds only plain
// data (pointers and integers set before setjmp), so nothing with a destructor is skipped; the
// image's memory is allocated by the caller between the header's read and the pixels' read.
#include "image_codec.hpp"

// clang-format off
#include <cstdio>  // jpeglib.h needs FILE and size_t first
#include <jpeglib.h>
#include <jerror.h>
// clang-format on
#include <png.h>
#include <zlib.h>

#include <cctype>
#include <csetjmp>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace forsense3d::detail {
namespace {

// ---------------------------------------------------------------------------------------------
// PNG

struct PngSource {
  const unsigned char* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
};

void PngReadBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->pos) png_error(png, "cut short");
  std::memcpy(out, src->data + src->pos, n);
  src->pos += n;
}

void PngError(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void PngWarning(png_structp, png_const_charp) {}

struct PngLayout {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int depth_bits = 8;  // of the decoded samples: 8 or 16
  int channels = 1;    // of the decoded pixels: 1 or 3
};

/// Reads the header and sets the transforms to `as`; false on an error.
bool PngReadHeader(png_structp png, png_infop info, DecodeAs as, PngLayout* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int bits = png_get_bit_depth(png, info);
  const int type = png_get_color_type(png, info);
  const bool grey_as_is =
      as == DecodeAs::kUnchanged && type == PNG_COLOR_TYPE_GRAY && (bits == 8 || bits == 16);
  if (grey_as_is) {
    if (bits == 16) png_set_swap(png);  // PNG is big-endian
  } else {
    png_set_expand(png);  // palette to RGB, grey below 8 bits to 8, tRNS to alpha
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    png_set_bgr(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = width;
  out->height = height;
  out->depth_bits = grey_as_is ? bits : 8;
  out->channels = grey_as_is ? 1 : 3;
  return png_get_rowbytes(png, info) == static_cast<png_size_t>(width) *
                                            static_cast<png_size_t>(out->channels) *
                                            static_cast<png_size_t>(out->depth_bits / 8);
}

bool PngReadPixels(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

/// A libpng read of `bytes` from memory: its structs made with it (ok() false where they could
/// not be) and destroyed with it. For functions that do not call setjmp themselves.
class PngRead {
 public:
  explicit PngRead(const std::string& bytes)
      : src_{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0},
        png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, PngError, PngWarning)) {
    if (png_) info_ = png_create_info_struct(png_);
    if (info_) png_set_read_fn(png_, &src_, PngReadBytes);
  }
  ~PngRead() {
    if (png_) png_destroy_read_struct(&png_, info_ ? &info_ : nullptr, nullptr);
  }
  PngRead(const PngRead&) = delete;
  PngRead& operator=(const PngRead&) = delete;
  bool ok() const { return png_ && info_; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  PngSource src_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

/// The pixels into `image` (already made at the header's size and type); false on an error.
bool PngReadInto(png_structp png, png_infop info, cv::Mat& image) {
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int v = 0; v < image.rows; ++v) rows[static_cast<size_t>(v)] = image.ptr(v);
  return PngReadPixels(png, info, rows.data());
}

cv::Mat DecodePng(const std::string& bytes, DecodeAs as) {
  PngRead read(bytes);
  cv::Mat image;
  PngLayout layout;
  if (read.ok() && PngReadHeader(read.png(), read.info(), as, &layout) && layout.width > 0 &&
      layout.height > 0 && layout.width <= 65535 && layout.height <= 65535) {
    const int type =
        layout.channels == 3 ? CV_8UC3 : (layout.depth_bits == 16 ? CV_16UC1 : CV_8UC1);
    image.create(static_cast<int>(layout.height), static_cast<int>(layout.width), type);
    if (!PngReadInto(read.png(), read.info(), image)) image.release();
  }
  return image;
}

/// Row v of 16-bit samples, each times `scale`, into row v of `out`.
void ScaleRow(const uint16_t* row, int v, int width, float scale, float* out) {
  float* o = out + static_cast<size_t>(v) * static_cast<size_t>(width);
  for (int u = 0; u < width; ++u) o[u] = static_cast<float>(row[u]) * scale;
}

/// The rows of a 16-bit grey PNG, each read into `row` and scaled into its row of `out`.
void ScaleRows(png_structp png, uint16_t* row, int width, int height, float scale, float* out) {
  for (int v = 0; v < height; ++v) {
    png_read_row(png, reinterpret_cast<png_bytep>(row), nullptr);
    ScaleRow(row, v, width, scale, out);
  }
}

bool PngReadScaledRows(png_structp png,
                       png_infop info,
                       uint16_t* row,
                       int width,
                       int height,
                       float scale,
                       float* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  ScaleRows(png, row, width, height, scale, out);
  png_read_end(png, info);
  return true;
}

struct PngSink {
  std::string* bytes = nullptr;
};

void PngWriteBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->bytes->append(reinterpret_cast<const char*>(data), n);
}
void PngFlush(png_structp) {}

bool PngWriteAll(
    png_structp png, png_infop info, const cv::Mat* image, int compression, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  const int channels = image->channels();
  const int bits = image->depth() == CV_16U ? 16 : 8;
  png_set_IHDR(png,
               info,
               static_cast<png_uint_32>(image->cols),
               static_cast<png_uint_32>(image->rows),
               bits,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  if (compression >= 0) {
    png_set_compression_level(png, compression);
  } else {  // tuned for speed: the sub filter and run-length coding at level 1
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  }
  png_write_info(png, info);
  if (bits == 16) png_set_swap(png);
  if (channels == 3) png_set_bgr(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

// ---------------------------------------------------------------------------------------------
// JPEG

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};

void JpegErrorExit(j_common_ptr c) { std::longjmp(reinterpret_cast<JpegError*>(c->err)->jump, 1); }
void JpegMessage(j_common_ptr) {}
/// libjpeg only warns of a file cut short (and fills the rest with grey): refused here. Its
/// other warnings (e.g. extraneous bytes before a marker, common in cameras' files) are not.
void JpegEmit(j_common_ptr c, int level) {
  if (level < 0 && c->err->msg_code == JWRN_JPEG_EOF)
    std::longjmp(reinterpret_cast<JpegError*>(c->err)->jump, 1);
}

bool JpegReadHeader(jpeg_decompress_struct* c, JpegError* err, const std::string* bytes) {
  if (setjmp(err->jump)) return false;
  jpeg_create_decompress(c);
  jpeg_mem_src(c,
               reinterpret_cast<const unsigned char*>(bytes->data()),
               static_cast<unsigned long>(bytes->size()));
  if (jpeg_read_header(c, TRUE) != JPEG_HEADER_OK) return false;
  c->out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(c);
  return c->output_components == 3;
}

bool JpegReadPixels(jpeg_decompress_struct* c, JpegError* err, cv::Mat* image) {
  if (setjmp(err->jump)) return false;
  while (c->output_scanline < c->output_height) {
    JSAMPROW row = image->ptr(static_cast<int>(c->output_scanline));
    if (jpeg_read_scanlines(c, &row, 1) != 1) return false;
  }
  jpeg_finish_decompress(c);
  return true;
}

cv::Mat DecodeJpeg(const std::string& bytes) {
  jpeg_decompress_struct c{};
  JpegError err{};
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegErrorExit;
  err.mgr.output_message = JpegMessage;
  err.mgr.emit_message = JpegEmit;
  cv::Mat image;
  if (JpegReadHeader(&c, &err, &bytes) && c.output_width > 0 && c.output_height > 0 &&
      c.output_width <= 65535 && c.output_height <= 65535) {
    image.create(static_cast<int>(c.output_height), static_cast<int>(c.output_width), CV_8UC3);
    if (!JpegReadPixels(&c, &err, &image)) image.release();
  }
  jpeg_destroy_decompress(&c);
  return image;
}

bool JpegWriteAll(jpeg_compress_struct* c,
                  JpegError* err,
                  const cv::Mat* image,
                  int quality,
                  unsigned char** out,
                  unsigned long* out_size) {
  if (setjmp(err->jump)) return false;
  jpeg_create_compress(c);
  jpeg_mem_dest(c, out, out_size);
  c->image_width = static_cast<JDIMENSION>(image->cols);
  c->image_height = static_cast<JDIMENSION>(image->rows);
  c->input_components = image->channels();
  c->in_color_space = image->channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(c);
  jpeg_set_quality(c, quality, TRUE);
  jpeg_start_compress(c, TRUE);
  while (c->next_scanline < c->image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image->ptr(static_cast<int>(c->next_scanline)));
    jpeg_write_scanlines(c, &row, 1);
  }
  jpeg_finish_compress(c);
  return true;
}

bool IsPng(const std::string& b) {
  return b.size() >= 8 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}
bool IsJpeg(const std::string& b) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xFF &&
         static_cast<unsigned char>(b[1]) == 0xD8 && static_cast<unsigned char>(b[2]) == 0xFF;
}

}  // namespace

cv::Mat DecodeImage(const std::string& bytes, DecodeAs as) {
  if (IsPng(bytes)) return DecodePng(bytes, as);
  if (IsJpeg(bytes)) return DecodeJpeg(bytes);
  return cv::Mat();
}

bool DecodeGrey16Png(
    const std::string& bytes, int width_px, int height_px, float scale, float* out) {
  if (!IsPng(bytes) || width_px <= 0 || height_px <= 0) return false;
  PngRead read(bytes);
  PngLayout layout;
  if (!read.ok() || !PngReadHeader(read.png(), read.info(), DecodeAs::kUnchanged, &layout) ||
      layout.channels != 1 || layout.depth_bits != 16 ||
      layout.width != static_cast<png_uint_32>(width_px) ||
      layout.height != static_cast<png_uint_32>(height_px))
    return false;
  if (png_get_interlace_type(read.png(), read.info()) == PNG_INTERLACE_NONE) {
    std::vector<uint16_t> row(static_cast<size_t>(width_px));
    return PngReadScaledRows(read.png(), read.info(), row.data(), width_px, height_px, scale, out);
  }
  // An interlaced image's passes fill the whole image: decoded whole first.
  cv::Mat whole(height_px, width_px, CV_16UC1);
  if (!PngReadInto(read.png(), read.info(), whole)) return false;
  for (int v = 0; v < height_px; ++v) ScaleRow(whole.ptr<uint16_t>(v), v, width_px, scale, out);
  return true;
}

bool EncodePng(const cv::Mat& image, int compression, std::string* bytes) {
  const int type = image.type();
  if ((type != CV_8UC1 && type != CV_16UC1 && type != CV_8UC3) || image.empty()) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, PngError, PngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  bytes->clear();
  PngSink sink{bytes};
  png_set_write_fn(png, &sink, PngWriteBytes, PngFlush);
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int v = 0; v < image.rows; ++v)
    rows[static_cast<size_t>(v)] = const_cast<png_bytep>(image.ptr(v));
  const bool ok = PngWriteAll(png, info, &image, compression, rows.data());
  png_destroy_write_struct(&png, &info);
  return ok;
}

bool EncodeJpeg(const cv::Mat& bgr, int quality, std::string* bytes) {
  if ((bgr.type() != CV_8UC3 && bgr.type() != CV_8UC1) || bgr.empty()) return false;
  jpeg_compress_struct c{};
  JpegError err{};
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegErrorExit;
  err.mgr.output_message = JpegMessage;
  unsigned char* out = nullptr;
  unsigned long out_size = 0;
  const bool ok = JpegWriteAll(&c, &err, &bgr, quality, &out, &out_size);
  jpeg_destroy_compress(&c);
  if (ok) bytes->assign(reinterpret_cast<const char*>(out), out_size);
  std::free(out);
  return ok;
}

bool WriteImageFile(const std::string& path, const cv::Mat& image, int png_compression) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  std::string bytes;
  bool ok = false;
  if (ext == ".png") {
    ok = EncodePng(image, png_compression, &bytes);
  } else if (ext == ".jpg" || ext == ".jpeg") {
    ok = EncodeJpeg(image, 95, &bytes);
  }
  if (!ok) return false;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  return static_cast<bool>(out);
}

}  // namespace forsense3d::detail
