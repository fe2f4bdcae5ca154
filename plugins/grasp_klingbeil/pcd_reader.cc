#include "pcd_reader.h"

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

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

bool lzf_decompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) return false;
      std::memcpy(out + op, in + ip, len);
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
      if (back + 1 > op || op + len > out_size) return false;
      const size_t ref = op - back - 1;
      if (ref + len <= op)
        std::memcpy(out + op, out + ref, len);
      else
        for (size_t k = 0; k < len; ++k) out[op + k] = out[ref + k];  // overlapping: a repeat
      op += len;
    }
  }
  return op == out_size;
}

PcdCloud read_pcd(const std::string& path) {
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
  if (fc && fc->size != 4) fc = nullptr;
  if (fl && (fl->size != 4 || fl->type == 'F')) fl = nullptr;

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

  // Not zero-filled: read or decompressed over in full (in a fresh process zero
  // filling these ~8 MB first cost as much as decoding them).
  const size_t raw_size = point_bytes * n;
  const std::unique_ptr<uint8_t[]> raw(new uint8_t[raw_size]);
  bool columns = false;  // binary_compressed stores each field's values together
  if (data == "binary") {
    f.read(reinterpret_cast<char*>(raw.get()), static_cast<std::streamsize>(raw_size));
    if (static_cast<size_t>(f.gcount()) != raw_size) fail(path, "PCD data is truncated");
  } else if (data == "binary_compressed") {
    uint8_t sizes[8];
    f.read(reinterpret_cast<char*>(sizes), 8);
    if (f.gcount() != 8) fail(path, "PCD data is truncated");
    const uint32_t packed = read_u32(sizes), unpacked = read_u32(sizes + 4);
    if (unpacked != raw_size) fail(path, "PCD compressed data has the wrong size");
    const std::unique_ptr<uint8_t[]> comp(new uint8_t[packed]);
    f.read(reinterpret_cast<char*>(comp.get()), packed);
    if (static_cast<uint32_t>(f.gcount()) != packed) fail(path, "PCD data is truncated");
    if (!lzf_decompress(comp.get(), packed, raw.get(), raw_size))
      fail(path, "PCD compressed data is corrupt");
    columns = true;
  } else {
    fail(path, "PCD DATA '" + data + "' is not ascii, binary or binary_compressed");
  }
  // Byte address of field fd of point i.
  auto at = [&](const Field& fd, size_t i) {
    return columns ? raw.get() + fd.offset * n + i * static_cast<size_t>(fd.size) * fd.count
                   : raw.get() + i * point_bytes + fd.offset;
  };
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&out.xyz[3 * i], at(*fx, i), 4);
    std::memcpy(&out.xyz[3 * i + 1], at(*fy, i), 4);
    std::memcpy(&out.xyz[3 * i + 2], at(*fz, i), 4);
    if (fc) set_colour(i, read_u32(at(*fc, i)));
    if (fl) out.label[i] = read_u32(at(*fl, i));
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
