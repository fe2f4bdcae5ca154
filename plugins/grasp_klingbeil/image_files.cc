#include "image_files.h"

#include <dlfcn.h>

#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <type_traits>

#include <png.h>
#include <tiffio.h>

#include "frame_io.h"

namespace checkout::grasp_klingbeil {
namespace {

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

// libpng reports errors by longjmp to the setjmp in the function that called it;
// the message is kept here until then.
struct PngError {
  char message[200] = "";
};
void png_error_fn(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg);
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// Fills `img` from an open PNG; returns an empty string or what was wrong.
// Only trivially destructible locals live across setjmp here, and the one set
// after it is volatile: a longjmp may restore a non-volatile local's stale value
// (the fuzzer found `rows` leaked on a truncated image that way).
std::string read_png(FILE* f, GrayImage* img) {
  PngError err;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  if (!png) return "out of memory";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "out of memory";
  }
  std::vector<png_bytep>* volatile rows = nullptr;
  if (setjmp(png_jmpbuf(png))) {
    delete rows;
    png_destroy_read_struct(&png, &info, nullptr);
    return std::string("not a readable PNG: ") + err.message;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info), type = png_get_color_type(png, info);
  const char* problem = nullptr;
  if (type != PNG_COLOR_TYPE_GRAY)
    problem = "depth image must have one channel";
  else if (depth != 16)
    problem = "depth image must be 16-bit (mm) or 32-bit float (m)";
  else if (w < 1 || h < 1 || w > 10000 || h > 10000)
    problem = "wrong size";
  if (problem) {
    png_destroy_read_struct(&png, &info, nullptr);
    if (std::strcmp(problem, "wrong size") == 0)
      return "wrong size " + std::to_string(w) + "x" + std::to_string(h) +
             " (need 16..10000 px per side)";
    return problem;
  }
  png_set_swap(png);  // PNG samples are big-endian
  img->width = static_cast<int>(w);
  img->height = static_cast<int>(h);
  img->is_float = false;
  img->u16.assign(static_cast<size_t>(w) * h, 0);
  rows = new std::vector<png_bytep>(h);
  for (png_uint_32 r = 0; r < h; ++r)
    (*rows)[r] = reinterpret_cast<png_bytep>(&img->u16[static_cast<size_t>(r) * w]);
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  delete rows;
  png_destroy_read_struct(&png, &info, nullptr);
  return "";
}

// libtiff's messages, the last error kept for the exception.
thread_local std::string tiff_error;
void tiff_error_fn(const char* module, const char* fmt, va_list ap) {
  char buf[256];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  tiff_error = buf;
}
void tiff_warning_fn(const char*, const char*, va_list) {}

// The libtiff calls read_tiff makes, looked up when the first TIFF is read: a
// tool that reads a PCD or a PNG never loads libtiff and the seven libraries it
// needs (issue 15: ~5 ms of every checkout-grasp process).
struct LibTiff {
  decltype(&TIFFSetErrorHandler) set_error_handler;
  decltype(&TIFFSetWarningHandler) set_warning_handler;
  decltype(&TIFFOpen) open;
  decltype(&TIFFClose) close;
  decltype(&TIFFGetField) get_field;
  decltype(&TIFFGetFieldDefaulted) get_field_defaulted;
  decltype(&TIFFIsTiled) is_tiled;
  decltype(&TIFFScanlineSize) scanline_size;
  decltype(&TIFFReadScanline) read_scanline;
};

// @throws std::runtime_error when libtiff cannot be loaded (then the next call tries again).
const LibTiff& libtiff() {
  static const LibTiff lib = [] {
    void* so = dlopen(CHECKOUT_LIBTIFF_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!so)
      throw std::runtime_error(
          std::string("cannot load " CHECKOUT_LIBTIFF_SONAME " to read TIFF: ") + dlerror());
    LibTiff t{};
    auto bind = [so](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(so, name));
      if (!fn) throw std::runtime_error(std::string(CHECKOUT_LIBTIFF_SONAME " has no ") + name);
    };
    bind(t.set_error_handler, "TIFFSetErrorHandler");
    bind(t.set_warning_handler, "TIFFSetWarningHandler");
    bind(t.open, "TIFFOpen");
    bind(t.close, "TIFFClose");
    bind(t.get_field, "TIFFGetField");
    bind(t.get_field_defaulted, "TIFFGetFieldDefaulted");
    bind(t.is_tiled, "TIFFIsTiled");
    bind(t.scanline_size, "TIFFScanlineSize");
    bind(t.read_scanline, "TIFFReadScanline");
    return t;
  }();
  return lib;
}

GrayImage read_tiff(const std::string& path) {
  const LibTiff* lib = nullptr;
  try {
    lib = &libtiff();
  } catch (const std::runtime_error& e) {
    throw FrameError(path + ": " + e.what());
  }
  const LibTiff& t = *lib;
  t.set_error_handler(tiff_error_fn);
  t.set_warning_handler(tiff_warning_fn);
  tiff_error.clear();
  std::unique_ptr<TIFF, void (*)(TIFF*)> tif(t.open(path.c_str(), "r"), t.close);
  if (!tif) throw FrameError(path + ": cannot read image: " + tiff_error);
  uint32_t w = 0, h = 0;
  uint16_t spp = 1, bps = 1, fmt = SAMPLEFORMAT_UINT;
  t.get_field(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  t.get_field(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  t.get_field_defaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  t.get_field_defaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bps);
  t.get_field_defaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &fmt);
  if (spp != 1) throw FrameError(path + ": depth image must have one channel");
  const bool is_float = bps == 32 && fmt == SAMPLEFORMAT_IEEEFP;
  if (!is_float && !(bps == 16 && fmt == SAMPLEFORMAT_UINT))
    throw FrameError(path + ": depth image must be 16-bit (mm) or 32-bit float (m)");
  if (t.is_tiled(tif.get())) throw FrameError(path + ": tiled TIFF is not supported (use strips)");
  if (w < 1 || h < 1 || w > 10000 || h > 10000)
    throw FrameError(path + ": wrong size " + std::to_string(w) + "x" + std::to_string(h) +
                     " (need 16..10000 px per side)");
  if (t.scanline_size(tif.get()) != static_cast<tmsize_t>(w) * (bps / 8))
    throw FrameError(path + ": unexpected TIFF row layout");
  GrayImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.is_float = is_float;
  const size_t n = static_cast<size_t>(w) * h;
  if (is_float)
    img.f32.assign(n, 0.f);
  else
    img.u16.assign(n, 0);
  for (uint32_t r = 0; r < h; ++r) {
    void* row = is_float ? static_cast<void*>(&img.f32[static_cast<size_t>(r) * w])
                         : static_cast<void*>(&img.u16[static_cast<size_t>(r) * w]);
    if (t.read_scanline(tif.get(), row, r, 0) < 0)
      throw FrameError(path + ": cannot read TIFF row " + std::to_string(r) + ": " + tiff_error);
  }
  return img;
}

std::string write_png(FILE* f, int width, int height, const uint8_t* rgb) {
  PngError err;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  if (!png) return "out of memory";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return "out of memory";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return err.message;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // Overlays are looked at, not archived: fast compression.
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  for (int r = 0; r < height; ++r)
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<size_t>(r) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return "";
}

bool ends_with_ci(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

}  // namespace

GrayImage read_gray_image(const std::string& path) {
  if (ends_with_ci(path, ".tif") || ends_with_ci(path, ".tiff")) return read_tiff(path);
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw FrameError(path + ": cannot read image");
  png_byte sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw FrameError(path + ": cannot read image (not a PNG)");
  std::rewind(f.get());
  GrayImage img;
  const std::string problem = read_png(f.get(), &img);
  if (!problem.empty()) throw FrameError(path + ": " + problem);
  return img;
}

void write_rgb_png(const std::string& path, int width, int height, const uint8_t* rgb) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) throw FrameError(path + ": cannot write PNG: " + std::strerror(errno));
  const std::string problem = write_png(f.get(), width, height, rgb);
  if (!problem.empty()) throw FrameError(path + ": cannot write PNG: " + problem);
  if (std::fflush(f.get()) != 0)
    throw FrameError(path + ": cannot write PNG: " + std::strerror(errno));
}

}  // namespace checkout::grasp_klingbeil
