#include "monolss/core/image_io.h"

#include <csetjmp>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include <jpeglib.h>
#include <png.h>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/png_encoder.h"

namespace monolss {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File Open(const std::string& path) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error(path + ": cannot read the image (" + (std::filesystem::exists(path) ? "unreadable" : "no such file") + ")");
  return f;
}

enum class Format { kPng, kJpeg, kOther };

Format Sniff(std::FILE* f) {
  unsigned char magic[8] = {};
  const size_t n = std::fread(magic, 1, 8, f);
  std::rewind(f);
  if (n == 8 && png_sig_cmp(magic, 0, 8) == 0) return Format::kPng;
  if (n >= 3 && magic[0] == 0xFF && magic[1] == 0xD8 && magic[2] == 0xFF) return Format::kJpeg;
  return Format::kOther;
}

// libpng's messages go to the error, not to stderr.
void OnPngError(png_structp png, png_const_charp message) {
  static_cast<std::string*>(png_get_error_ptr(png))->assign(message);
  png_longjmp(png, 1);
}
void OnPngWarning(png_structp, png_const_charp) {}

// The message of a decoding failure, built outside the function that called setjmp (no C++
// object of that function may live across the longjmp).
[[gnu::noinline]] bool DecodeFailure(std::string* problem, const char* kind, const char* detail) {
  *problem = std::string(kind) + " (" + detail + ")";
  return false;
}

// libpng reports errors through longjmp; no C++ object lives between setjmp and it.
// With header_only, only `size` (width, height) is read; else `image` too.
bool DecodePng(std::FILE* f, cv::Mat* image, bool header_only, std::pair<int, int>* size, std::string* problem) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, problem, OnPngError, OnPngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    *problem = "out of memory";
    return false;
  }
  std::vector<png_bytep>* rows = new std::vector<png_bytep>();
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    delete rows;
    return DecodeFailure(problem, "corrupt or truncated PNG", problem->c_str());
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  *size = {static_cast<int>(width), static_cast<int>(height)};
  if (header_only) {
    png_destroy_read_struct(&png, &info, nullptr);
    delete rows;
    return true;
  }
  const int colour = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  if (depth == 16) png_set_strip_16(png);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((colour & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((colour & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<size_t>(width) * 3) png_error(png, "unexpected row size");
  image->create(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
  rows->resize(height);
  for (png_uint_32 r = 0; r < height; ++r) (*rows)[r] = image->ptr<uchar>(static_cast<int>(r));
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  delete rows;
  return true;
}

struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void OnJpegError(j_common_ptr cinfo) {
  JpegError* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// A warning while decoding means damaged data (libjpeg would fill the rest of a truncated
// file with grey): an error here. Trace messages (level > 0) are ignored.
void OnJpegMessage(j_common_ptr cinfo, int level) {
  if (level < 0) OnJpegError(cinfo);
}

bool DecodeJpeg(std::FILE* f, cv::Mat* image, bool header_only, std::pair<int, int>* size, std::string* problem) {
  jpeg_decompress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = OnJpegError;
  error.manager.emit_message = OnJpegMessage;
  error.message[0] = '\0';
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return DecodeFailure(problem, "corrupt or truncated JPEG", error.message);
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, f);
  jpeg_read_header(&cinfo, TRUE);
  *size = {static_cast<int>(cinfo.image_width), static_cast<int>(cinfo.image_height)};
  if (header_only) {
    jpeg_destroy_decompress(&cinfo);
    return true;
  }
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
    std::snprintf(error.message, sizeof(error.message), "CMYK JPEGs are not supported");
    std::longjmp(error.jump, 1);
  }
  cinfo.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  image->create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width), CV_8UC3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = image->ptr<uchar>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

// Decodes the image (with header_only, its size alone).
cv::Mat Decode(const std::string& path, bool header_only, std::pair<int, int>* size) {
  const File f = Open(path);
  cv::Mat image;
  std::string problem;
  bool ok = false;
  switch (Sniff(f.get())) {
    case Format::kPng: ok = DecodePng(f.get(), &image, header_only, size, &problem); break;
    case Format::kJpeg: ok = DecodeJpeg(f.get(), &image, header_only, size, &problem); break;
    case Format::kOther: problem = "not a PNG or JPEG file"; break;
  }
  if (!ok) throw Error(path + ": cannot read the image: " + problem);
  return image;
}

}  // namespace

void CheckImagePixels(const std::string& path, int width, int height, int64_t max_pixels) {
  const int64_t pixels = int64_t{width} * height;
  if (pixels > max_pixels) {
    throw Error(path + ": the image is " + std::to_string(width) + " x " + std::to_string(height) + " = " +
                std::to_string(pixels) + " pixels, more than the " + std::to_string(max_pixels) +
                " pixels allowed (--max-image-pixels raises the budget)");
  }
}

cv::Mat ReadImage(const std::string& path, int64_t max_pixels) {
  std::pair<int, int> size;
  Decode(path, true, &size);
  CheckImagePixels(path, size.first, size.second, max_pixels);
  return Decode(path, false, &size);
}

std::pair<int, int> ReadImageSize(const std::string& path) {
  std::pair<int, int> size;
  Decode(path, true, &size);
  if (size.first <= 0 || size.second <= 0) throw Error(path + ": the image has no size");
  return size;
}

std::string EncodeJpeg(const cv::Mat& image, int quality) {
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1) || image.empty()) {
    throw Error("JPEG encoding: expected an 8-bit BGR or grey image");
  }
  jpeg_compress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = OnJpegError;
  struct Destination {
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
  };
  Destination* const dest = new Destination();  // set before setjmp: valid after a longjmp
  if (setjmp(error.jump)) {
    jpeg_destroy_compress(&cinfo);
    std::free(dest->buffer);
    delete dest;
    throw Error(std::string("JPEG encoding failed: ") + error.message);
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &dest->buffer, &dest->size);
  cinfo.image_width = image.cols;
  cinfo.image_height = image.rows;
  cinfo.input_components = image.channels();
  cinfo.in_color_space = image.channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<uchar*>(image.ptr<uchar>(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  std::string out(reinterpret_cast<const char*>(dest->buffer), dest->size);
  std::free(dest->buffer);
  delete dest;
  return out;
}

void WriteImage(const std::string& path, const cv::Mat& image, int jpeg_quality) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" || ext == ".JPEG") {
    WriteFileAtomically(path, EncodeJpeg(image, jpeg_quality));
  } else if (ext == ".png" || ext == ".PNG") {
    WriteFileAtomically(path, EncodePng(image));
  } else {
    throw Error(path + ": unknown image type (use .png, .jpg or .jpeg)");
  }
}

}  // namespace monolss
