#include "monolss/core/png_encoder.h"

#include <png.h>
#include <zlib.h>

#include <vector>

#include "monolss/core/error.h"

namespace monolss {
namespace {

void AppendBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}

void Flush(png_structp) {}

std::string Encode(const cv::Mat& image, bool fast) {
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1)) {
    throw Error("PNG encoding: expected an 8-bit BGR or grey image");
  }
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error("PNG encoding: out of memory");
  }
  std::vector<png_bytep> rows(image.rows);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("PNG encoding failed");
  }
  png_set_write_fn(png, &out, AppendBytes, Flush);
  png_set_IHDR(png, info, image.cols, image.rows, 8,
               image.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (fast) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
  }
  png_write_info(png, info);
  if (image.channels() == 3) png_set_bgr(png);
  for (int r = 0; r < image.rows; ++r) rows[r] = const_cast<png_bytep>(image.ptr<uchar>(r));
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace

std::string EncodePngFast(const cv::Mat& image) { return Encode(image, true); }

std::string EncodePng(const cv::Mat& image) { return Encode(image, false); }

}  // namespace monolss
