#include "pcd_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace checkout::grasp_klingbeil {
namespace {

struct Field {
  std::string name;
  int size = 4, count = 1;
  char type = 'F';
  size_t offset = 0;  // within a point (binary), or first column (ascii)
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

// A whole file mapped read-only (empty files map to nothing).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail(path, "cannot open file");
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      ::close(fd);
      fail(path, "cannot stat file");
    }
    size_ = static_cast<size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        fail(path, "cannot map file");
      }
      data_ = static_cast<const uint8_t*>(p);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<uint8_t*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

// The longest output of one LZF token (a back reference of 7 + 255 + 2 bytes),
// and the farthest it reaches back.
constexpr size_t kMaxToken = 264;
constexpr size_t kMaxBack = 8192;

bool lzf_decompress_stream(const uint8_t* in, size_t in_size, size_t out_size,
                           const std::function<void(const uint8_t*, size_t, size_t)>& sink) {
  constexpr size_t kWindow = size_t{1} << 16;
  const std::unique_ptr<uint8_t[]> buf(new uint8_t[kWindow]);
  size_t ip = 0, op = 0, base = 0;  // buf[0] holds output byte `base`
  while (ip < in_size) {
    if (op + kMaxToken > kWindow) {
      // Hand on all but the last kMaxBack bytes (rounded to 4-byte output offsets).
      const size_t keep = kMaxBack + ((base + op - kMaxBack) & 3);
      sink(buf.get(), base, op - keep);
      std::memmove(buf.get(), buf.get() + op - keep, keep);
      base += op - keep;
      op = keep;
    }
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const size_t len = ctrl + 1;
      if (ip + len > in_size || base + op + len > out_size) return false;
      std::memcpy(buf.get() + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // a back reference
      size_t len = ctrl >> 5;
      size_t back = static_cast<size_t>(ctrl & 0x1f) << 8;
      if (len == 7) {
        if (ip >= in_size) return false;
        len += in[ip++];
      }
      if (ip >= in_size) return false;
      back += in[ip++];
      len += 2;
      if (back + 1 > op || base + op + len > out_size) return false;
      uint8_t* out = buf.get() + op;
      const uint8_t* ref = out - back - 1;
      if (back + 1 >= len)
        std::memcpy(out, ref, len);
      else
        for (size_t k = 0; k < len; ++k) out[k] = ref[k];  // overlapping: a repeat
      op += len;
    }
  }
  if (base + op != out_size) return false;
  sink(buf.get(), base, op);
  return true;
}

bool lzf_decompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  return lzf_decompress_stream(in, in_size, out_size,
                               [&](const uint8_t* data, size_t offset, size_t len) {
                                 std::memcpy(out + offset, data, len);
                               });
}

PcdCloud read_pcd(const std::string& path, bool colour_and_label) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open file");
  std::vector<Field> fields;
  long width = -1, height = -1, points = -1;
  std::string data, line;
  while (data.empty() && std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "FIELDS") {
      std::string name;
      while (ss >> name) fields.push_back({name});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      for (Field& fd : fields) {
        if (key == "SIZE")
          ss >> fd.size;
        else if (key == "TYPE")
          ss >> fd.type;
        else
          ss >> fd.count;
      }
      if (!ss) fail(path, "PCD header: " + key + " does not match FIELDS");
    } else if (key == "WIDTH")
      ss >> width;
    else if (key == "HEIGHT")
      ss >> height;
    else if (key == "POINTS")
      ss >> points;
    else if (key == "DATA")
      ss >> data;
  }
  if (data.empty() || fields.empty() || width <= 0 || height <= 0)
    fail(path, "not a PCD file (no FIELDS, WIDTH, HEIGHT or DATA)");
  // The size bound first: WIDTH * HEIGHT of two huge values overflows (found by frame_io_fuzz).
  if (width > 10000 || height > 10000) fail(path, "PCD is larger than 10000 px per side");
  if (points >= 0 && points != width * height) fail(path, "PCD header: POINTS is not WIDTH*HEIGHT");
  size_t point_bytes = 0;
  int column = 0;
  for (Field& fd : fields) {
    if (fd.size <= 0 || fd.count <= 0 || fd.size > 8)
      fail(path, "PCD header: bad SIZE or COUNT of " + fd.name);
    fd.offset = data == "ascii" ? static_cast<size_t>(column) : point_bytes;
    point_bytes += static_cast<size_t>(fd.size) * fd.count;
    column += fd.count;
  }
  auto find = [&](const char* name) -> const Field* {
    for (const Field& fd : fields)
      if (fd.name == name) return &fd;
    return nullptr;
  };
  const Field* fx = find("x");
  const Field* fy = find("y");
  const Field* fz = find("z");
  if (!fx || !fy || !fz) fail(path, "PCD has no x y z fields");
  for (const Field* fd : {fx, fy, fz})
    if (fd->type != 'F' || fd->size != 4)
      fail(path, "PCD field " + fd->name + " is not a 4-byte float");
  const Field* fc = find("rgb") ? find("rgb") : find("rgba");
  const Field* fl = find("label");
  if (fc && (fc->size != 4 || !colour_and_label)) fc = nullptr;
  if (fl && (fl->size != 4 || fl->type == 'F' || !colour_and_label)) fl = nullptr;

  PcdCloud out;
  out.width = static_cast<int>(width);
  out.height = static_cast<int>(height);
  const size_t n = static_cast<size_t>(width) * height;
  out.xyz.resize(3 * n);
  if (fc) out.rgb.resize(3 * n);
  if (fl) out.label.resize(n);
  auto set_colour = [&](size_t i, uint32_t c) {
    out.rgb[3 * i] = static_cast<uint8_t>(c >> 16);
    out.rgb[3 * i + 1] = static_cast<uint8_t>(c >> 8);
    out.rgb[3 * i + 2] = static_cast<uint8_t>(c);
  };

  if (data == "ascii") {
    std::vector<std::string> tok;
    for (size_t i = 0; i < n; ++i) {
      if (!std::getline(f, line)) fail(path, "PCD data is truncated");
      std::istringstream ss(line);
      tok.clear();
      for (std::string t; ss >> t;) tok.push_back(t);
      if (static_cast<int>(tok.size()) < column)
        fail(path, "PCD data line " + std::to_string(i + 1) + " is short");
      for (int a = 0; a < 3; ++a) {
        const Field* fd = a == 0 ? fx : a == 1 ? fy : fz;
        out.xyz[3 * i + a] = std::strtof(tok[fd->offset].c_str(), nullptr);
      }
      if (fc) {
        const std::string& t = tok[fc->offset];
        uint32_t c = 0;
        if (fc->type == 'F') {
          const float v = std::strtof(t.c_str(), nullptr);
          std::memcpy(&c, &v, 4);
        } else {
          c = static_cast<uint32_t>(std::strtoul(t.c_str(), nullptr, 10));
        }
        set_colour(i, c);
      }
      if (fl)
        out.label[i] = static_cast<uint32_t>(std::strtoul(tok[fl->offset].c_str(), nullptr, 10));
    }
    return out;
  }

  // The file is mapped, not read into a buffer: its pages are the page cache's,
  // while fresh memory costs more to first touch than decoding it (issue 15).
  const std::streamoff data_start = f.tellg();
  if (data_start < 0) fail(path, "PCD data is truncated");
  const MappedFile file(path);
  const size_t start = static_cast<size_t>(data_start);
  const uint8_t* data_bytes = file.data() + std::min(start, file.size());
  const size_t data_size = file.size() - std::min(start, file.size());
  const size_t raw_size = point_bytes * n;

  // One field's first 4 bytes of point i (x, y, z, colour or label) into `out`.
  enum Kind { kX, kY, kZ, kColour, kLabel };
  auto store = [&](Kind kind, size_t i, const uint8_t* p) {
    switch (kind) {
      case kX:
      case kY:
      case kZ:
        std::memcpy(&out.xyz[3 * i + kind], p, 4);
        break;
      case kColour:
        set_colour(i, read_u32(p));
        break;
      case kLabel:
        out.label[i] = read_u32(p);
        break;
    }
  };
  struct Wanted {
    const Field* field;
    Kind kind;
  };
  std::vector<Wanted> wanted = {{fx, kX}, {fy, kY}, {fz, kZ}};
  if (fc) wanted.push_back({fc, kColour});
  if (fl) wanted.push_back({fl, kLabel});

  if (data == "binary") {
    if (data_size < raw_size) fail(path, "PCD data is truncated");
    for (size_t i = 0; i < n; ++i)
      for (const Wanted& w : wanted)
        store(w.kind, i, data_bytes + i * point_bytes + w.field->offset);
  } else if (data == "binary_compressed") {
    if (data_size < 8) fail(path, "PCD data is truncated");
    const uint32_t packed = read_u32(data_bytes), unpacked = read_u32(data_bytes + 4);
    if (unpacked != raw_size) fail(path, "PCD compressed data has the wrong size");
    if (data_size - 8 < packed) fail(path, "PCD data is truncated");
    // Each field's values are stored together (columns): field fd's column starts
    // at byte fd.offset * n, with a stride of its size * count.
    bool aligned = true;
    for (const Wanted& w : wanted)
      aligned = aligned && (w.field->offset * n) % 4 == 0 &&
                (static_cast<size_t>(w.field->size) * w.field->count) % 4 == 0;
    auto columns_into_out = [&](const uint8_t* piece, size_t offset, size_t len) {
      for (const Wanted& w : wanted) {
        const size_t stride = static_cast<size_t>(w.field->size) * w.field->count;
        const size_t col = w.field->offset * n, col_end = col + stride * n;
        const size_t a = std::max(offset, col), b = std::min(offset + len, col_end);
        if (a >= b) continue;
        // First point whose value starts in [a, b); with 4-aligned pieces and
        // strides no value's first 4 bytes are split between pieces.
        for (size_t i = (a - col + stride - 1) / stride; col + i * stride + 4 <= b; ++i)
          store(w.kind, i, piece + (col + i * stride - offset));
      }
    };
    bool ok;
    if (aligned) {
      ok = lzf_decompress_stream(data_bytes + 8, packed, raw_size, columns_into_out);
    } else {
      const std::unique_ptr<uint8_t[]> raw(new uint8_t[raw_size]);
      ok = lzf_decompress(data_bytes + 8, packed, raw.get(), raw_size);
      if (ok) columns_into_out(raw.get(), 0, raw_size);
    }
    if (!ok) fail(path, "PCD compressed data is corrupt");
  } else {
    fail(path, "PCD DATA '" + data + "' is not ascii, binary or binary_compressed");
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
