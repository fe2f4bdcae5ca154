// The own PCD reader against PCL's, field by field, in every storage format, and
// the LZF window decoder against the whole-buffer one.
#include "pcd_reader.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

namespace checkout::grasp_klingbeil {
namespace {

namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "grasp_klingbeil_pcd_reader_test";
  fs::create_directories(dir);
  return dir / name;
}

uint32_t bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

// Every field of `read` equals PCL's cloud bit for bit (NaN included).
void expect_same(const pcl::PointCloud<pcl::PointXYZRGBL>& pcl_cloud, const PcdCloud& read) {
  ASSERT_EQ(read.width, static_cast<int>(pcl_cloud.width));
  ASSERT_EQ(read.height, static_cast<int>(pcl_cloud.height));
  ASSERT_EQ(read.xyz.size(), 3 * pcl_cloud.size());
  ASSERT_EQ(read.rgb.size(), 3 * pcl_cloud.size());
  ASSERT_EQ(read.label.size(), pcl_cloud.size());
  size_t differing = 0;
  for (size_t i = 0; i < pcl_cloud.size(); ++i) {
    const pcl::PointXYZRGBL& p = pcl_cloud[i];
    differing += bits(read.xyz[3 * i]) != bits(p.x) || bits(read.xyz[3 * i + 1]) != bits(p.y) ||
                 bits(read.xyz[3 * i + 2]) != bits(p.z) || read.rgb[3 * i] != p.r ||
                 read.rgb[3 * i + 1] != p.g || read.rgb[3 * i + 2] != p.b ||
                 read.label[i] != p.label;
  }
  EXPECT_EQ(differing, 0u);
}

// A 640x480 cloud with runs (which LZF turns into back references across many
// 64 KiB windows), noise (literals) and NaN holes.
pcl::PointCloud<pcl::PointXYZRGBL> test_cloud() {
  pcl::PointCloud<pcl::PointXYZRGBL> c(640, 480);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.002f, 0.002f);
  for (size_t i = 0; i < c.size(); ++i) {
    pcl::PointXYZRGBL& p = c[i];
    const int u = static_cast<int>(i % 640), v = static_cast<int>(i / 640);
    const bool hole = (u / 40 + v / 30) % 7 == 0;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    p.x = hole ? nan : 0.001f * (u - 320) + (v > 240 ? noise(rng) : 0.f);
    p.y = hole ? nan : 0.001f * (v - 240);
    p.z = hole ? nan : 1.0f + (u > 320 ? noise(rng) : 0.f);
    p.r = static_cast<uint8_t>(u);
    p.g = static_cast<uint8_t>(v);
    p.b = static_cast<uint8_t>(u / 64 == 3 ? rng() : 17);
    p.label = static_cast<uint32_t>(v / 48);
  }
  c.is_dense = false;
  return c;
}

TEST(GraspKlingbeilPcdReader, EveryFormatReadsAsPclWritesIt) {
  const pcl::PointCloud<pcl::PointXYZRGBL> cloud = test_cloud();
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(temp("c.pcd").string(), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(temp("b.pcd").string(), cloud), 0);
  pcl::PointCloud<pcl::PointXYZRGBL> small(32, 24);
  for (size_t i = 0; i < small.size(); ++i) small[i] = cloud[i * 7];
  ASSERT_EQ(pcl::io::savePCDFileASCII(temp("a.pcd").string(), small), 0);
  for (const char* name : {"c.pcd", "b.pcd"}) {
    SCOPED_TRACE(name);
    pcl::PointCloud<pcl::PointXYZRGBL> back;
    ASSERT_EQ(pcl::io::loadPCDFile(temp(name).string(), back), 0);
    const PcdCloud all = read_pcd(temp(name).string());
    expect_same(back, all);
    const PcdCloud depth_only = read_pcd(temp(name).string(), false);
    EXPECT_TRUE(depth_only.rgb.empty());
    EXPECT_TRUE(depth_only.label.empty());
    EXPECT_TRUE(std::memcmp(depth_only.xyz.data(), all.xyz.data(), 4 * all.xyz.size()) == 0);
  }
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  ASSERT_EQ(pcl::io::loadPCDFile(temp("a.pcd").string(), back), 0);
  const PcdCloud ascii = read_pcd(temp("a.pcd").string());
  ASSERT_EQ(ascii.xyz.size(), 3 * back.size());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_EQ(ascii.label[i], back[i].label);
}

TEST(GraspKlingbeilPcdReader, DevSceneReadsAsPclReadsIt) {
  const char* path = "../shared/data/scenes/mosd_learn36.pcd";
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path << " (run from the repo root)";
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  expect_same(back, read_pcd(path));
}

// The window decoder hands on the same bytes as the whole-buffer decoder, in
// pieces on 4-byte boundaries, and both refuse a cut or a corrupted stream.
TEST(GraspKlingbeilPcdReader, WindowDecoderMatchesWholeBufferDecoder) {
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(temp("w.pcd").string(), test_cloud()), 0);
  std::ifstream f(temp("w.pcd"), std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(f)), {});
  const size_t data = file.find("DATA binary_compressed\n") + 23;
  uint32_t packed, unpacked;
  std::memcpy(&packed, file.data() + data, 4);
  std::memcpy(&unpacked, file.data() + data + 4, 4);
  const auto* in = reinterpret_cast<const uint8_t*>(file.data() + data + 8);
  std::vector<uint8_t> whole(unpacked), pieces(unpacked, 0xAB);
  ASSERT_TRUE(lzf_decompress(in, packed, whole.data(), whole.size()));
  size_t next = 0, count = 0;
  bool aligned = true;
  ASSERT_TRUE(
      lzf_decompress_stream(in, packed, unpacked, [&](const uint8_t* p, size_t off, size_t n) {
        aligned = aligned && off == next && off % 4 == 0;
        std::memcpy(pieces.data() + off, p, n);
        next = off + n;
        ++count;
      }));
  EXPECT_TRUE(aligned);
  EXPECT_GT(count, 10u);
  EXPECT_EQ(next, size_t{unpacked});
  EXPECT_TRUE(whole == pieces);

  auto sink = [](const uint8_t*, size_t, size_t) {};
  EXPECT_FALSE(lzf_decompress_stream(in, packed - 5, unpacked, sink));
  EXPECT_FALSE(lzf_decompress_stream(in, packed, unpacked + 1, sink));
  std::vector<uint8_t> bad(in, in + packed);
  bad[0] = 0xFF;  // a back reference before the first byte
  EXPECT_FALSE(lzf_decompress_stream(bad.data(), bad.size(), unpacked, sink));
  EXPECT_FALSE(lzf_decompress(bad.data(), bad.size(), whole.data(), whole.size()));

  // The reader names a cut compressed file.
  std::ofstream(temp("cut.pcd"), std::ios::binary) << file.substr(0, file.size() - 100);
  try {
    read_pcd(temp("cut.pcd").string());
    ADD_FAILURE() << "a cut file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), temp("cut.pcd").string() + ": PCD data is truncated");
  }
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
