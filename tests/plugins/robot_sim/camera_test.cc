// Camera credibility: depth of a plane and its noise against the Kinect model,
// projector shadows, and barcode decodability against the viewing angle.
#include <zbar.h>

#include <gtest/gtest.h>

#include <cmath>

#include "catalogue.h"
#include "color_camera.h"
#include "depth_camera.h"
#include "ray_caster.h"
#include "world.h"

namespace checkout::robot_sim {
namespace {

Primitive wall(double z) {
  Primitive p;
  p.type = Shape::kBox;
  p.half = Eigen::Vector3d(3, 3, 0.01);
  p.pos = Eigen::Vector3d(0, 0, z + 0.01);
  p.bound = p.half.norm();
  return p;
}

TEST(DepthCameraTest, PlaneAtOneMetreReadsOneMetreWithModelNoise) {
  const DepthCamera cam(Eigen::Isometry3d::Identity(), Pinhole{}, KinectNoise{});
  NoiseRng rng(3);
  DepthImage img;
  cam.render({wall(1.0)}, rng, &img);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int v = 190; v < 290; ++v)
    for (int u = 270; u < 370; ++u) {
      const float z = img.xyz[3 * (v * 640 + u) + 2];
      ASSERT_FALSE(std::isnan(z));
      sum += z;
      sum2 += z * z;
      ++n;
    }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  const double model = cam.noise().plane_sigma(1.0, 525);
  EXPECT_NEAR(mean, 1.0, 0.002);
  EXPECT_NEAR(sigma, model, 0.3 * model) << "model " << model;
}

TEST(DepthCameraTest, ProjectorShadowBesideAStep) {
  // A box 0.8 m away in front of a wall at 1.2 m: dark band fb (1/z1 - 1/z2) px wide.
  Primitive front;
  front.half = Eigen::Vector3d(0.1, 0.1, 0.05);
  front.pos = Eigen::Vector3d(0, 0, 0.85);
  front.bound = front.half.norm();
  KinectNoise noise;
  noise.edge_dropout = 0;
  const DepthCamera cam(Eigen::Isometry3d::Identity(), Pinhole{}, noise);
  NoiseRng rng(5);
  DepthImage img;
  cam.render({wall(1.2), front}, rng, &img);
  // The band lies left of the box's edge (u = 253.9); count holes on that stretch of rows.
  const double expected = 525 * 0.075 * (1 / 0.8 - 1 / 1.2);
  for (int v : {220, 240, 260}) {
    int holes = 0;
    for (int u = 200; u < 262; ++u) holes += std::isnan(img.xyz[3 * (v * 640 + u) + 2]);
    EXPECT_NEAR(holes, expected, 2.5) << "row " << v;
  }
  // Nothing is shadowed on the box's right side.
  for (int u = 390; u < 440; ++u) EXPECT_FALSE(std::isnan(img.xyz[3 * (240 * 640 + u) + 2])) << u;
}

// What zbar reads in the colour camera's frame of `p` alone (optical axis +z).
std::string decode_primitive(const Primitive& p) {
  const ColorCamera cam(Eigen::Isometry3d::Identity(), ColorCameraModel{});
  ColorImage img;
  cam.render({p}, NoiseKey{11, 0}, &img);
  std::vector<uint8_t> grey(static_cast<size_t>(img.width) * img.height);
  for (size_t i = 0; i < grey.size(); ++i)
    grey[i] = static_cast<uint8_t>(
        (77 * img.rgb[3 * i] + 150 * img.rgb[3 * i + 1] + 29 * img.rgb[3 * i + 2]) >> 8);
  zbar::ImageScanner scanner;
  scanner.set_config(zbar::ZBAR_NONE, zbar::ZBAR_CFG_ENABLE, 0);
  scanner.set_config(zbar::ZBAR_EAN13, zbar::ZBAR_CFG_ENABLE, 1);
  scanner.set_config(zbar::ZBAR_UPCA, zbar::ZBAR_CFG_ENABLE, 1);
  zbar::Image zimg(img.width, img.height, "Y800", grey.data(), grey.size());
  scanner.scan(zimg);
  for (auto s = zimg.symbol_begin(); s != zimg.symbol_end(); ++s) return s->get_data();
  return "";
}

// Label facing the camera at the presentation distance, then turned 80 deg.
std::string decode_label_at(double yaw) {
  const Catalogue cat = Catalogue::load(Catalogue::default_path());
  const Item& soap = cat.find("soap_bar");  // EAN-13 on its +x face
  Primitive p;
  p.type = Shape::kBox;
  p.half = Eigen::Vector3d(soap.half[0], soap.half[1], soap.half[2]);
  p.label = &soap.label;
  p.albedo = Eigen::Vector3d(soap.color[0], soap.color[1], soap.color[2]);
  p.bound = p.half.norm();
  // Camera optical axis = base +z here; the +x face turned toward the camera (-z), then yawed.
  const Eigen::Matrix3d face_to_cam = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.rot = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitX()).toRotationMatrix() * face_to_cam;
  p.pos = Eigen::Vector3d(0, 0, 0.22);
  return decode_primitive(p);
}

TEST(ColorCameraTest, FacingLabelDecodesAndEightyDegreesDoesNot) {
  EXPECT_EQ(decode_label_at(0.0), "8712561001939");
  EXPECT_EQ(decode_label_at(80.0 * M_PI / 180), "");
}

// The cream tube's body (28 mm) at the presentation distance, its label's centre
// toward the camera, axis across the view: the ladder symbol (bars across the
// axis) reads; the same symbol as a picket fence wraps 150 deg round the tube and
// does not.
TEST(ColorCameraTest, LadderLabelOnASmallTubeReadsAndAPicketFenceDoesNot) {
  const Catalogue cat = Catalogue::load(Catalogue::default_path());
  const Item& tube = cat.find("antiseptic_cream_tube");
  ASSERT_TRUE(tube.label.ladder);
  const ItemPart& body = tube.parts[tube.label_part];
  Primitive p;
  p.type = Shape::kCylinder;
  p.half = Eigen::Vector3d(body.half[0], body.half[1], 0);
  p.label = &tube.label;
  p.albedo = Eigen::Vector3d(tube.color[0], tube.color[1], tube.color[2]);
  p.bound = std::hypot(body.half[0], body.half[1]);
  p.rot =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // local +x -> -z
  p.pos = Eigen::Vector3d(0, 0, 0.22);
  EXPECT_EQ(decode_primitive(p), tube.code);
  Label picket = tube.label;
  picket.ladder = false;
  p.label = &picket;
  EXPECT_EQ(decode_primitive(p), "");
}

// A label flat on a cylinder's end disc reads when that end faces the camera,
// and not from the other end.
TEST(ColorCameraTest, EndDiscLabelReadsFacingTheCamera) {
  Label l;
  l.axis = 2;
  l.sign = 1;
  const Catalogue cat = Catalogue::load(Catalogue::default_path());
  l.modules = cat.find("soap_bar").label.modules;
  Primitive p;
  p.type = Shape::kCylinder;
  p.half = Eigen::Vector3d(0.041, 0.024, 0);
  p.label = &l;
  p.albedo = Eigen::Vector3d(0.6, 0.6, 0.62);
  p.bound = std::hypot(0.041, 0.024);
  p.rot = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // local +z -> -z
  p.pos = Eigen::Vector3d(0, 0, 0.22);
  EXPECT_EQ(decode_primitive(p), "8712561001939");
  p.rot = Eigen::Matrix3d::Identity();  // the label's end faces away
  EXPECT_EQ(decode_primitive(p), "");
}

// A labelled box before the lens, a tilted capsule half out of the frame and a
// table-like slab that reaches behind the camera (its corners behind the lens).
std::vector<Primitive> crop_scene(const Catalogue& cat) {
  const Item& soap = cat.find("soap_bar");
  Primitive box;
  box.type = Shape::kBox;
  box.half = Eigen::Vector3d(soap.half[0], soap.half[1], soap.half[2]);
  box.label = &soap.label;
  box.rot = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  box.pos = Eigen::Vector3d(0.01, -0.02, 0.22);
  box.bound = box.half.norm();
  Primitive cap;
  cap.type = Shape::kCapsule;
  cap.half = Eigen::Vector3d(0.02, 0.05, 0);
  cap.rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cap.pos = Eigen::Vector3d(0.16, 0.03, 0.3);
  cap.bound = 0.07;
  Primitive slab;
  slab.type = Shape::kBox;
  slab.half = Eigen::Vector3d(0.3, 0.01, 1.2);
  slab.pos = Eigen::Vector3d(0, 0.35, 0.8);
  slab.bound = slab.half.norm();
  return {box, cap, slab};
}

TEST(ColorCameraTest, ScreenRectHoldsEveryPixelThatSeesSomething) {
  const Catalogue cat = Catalogue::load(Catalogue::default_path());
  const Pinhole k{200, 150, 162.5, 162.5, 99.5, 74.5};
  const std::vector<Primitive> all = crop_scene(cat);
  for (const std::vector<Primitive>& prims :
       {all, std::vector<Primitive>{all[0]}, std::vector<Primitive>{all[1]}}) {
    const PixelRect r = screen_rect(prims, Eigen::Isometry3d::Identity(), k, 0);
    ASSERT_FALSE(r.empty());
    int hits_inside = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d d =
            Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0).normalized();
        Hit h;
        const bool hit = cast_ray(prims, Eigen::Vector3d::Zero(), d, 1e9, &h);
        const bool inside = u >= r.u0 && u < r.u1 && v >= r.v0 && v < r.v1;
        EXPECT_FALSE(hit && !inside)
            << "pixel " << u << ", " << v << " sees primitive " << h.prim << " outside the rect";
        hits_inside += hit && inside;
      }
    EXPECT_GT(hits_inside, 0);
  }
  // The slab reaches behind the lens and covers the lower part of the frame to its edges.
  const PixelRect slab = screen_rect({all[2]}, Eigen::Isometry3d::Identity(), k, 0);
  EXPECT_EQ(slab.v1, k.height);
  EXPECT_EQ(slab.u0, 0);
  EXPECT_EQ(slab.u1, k.width);
  // The label box alone is a small part of the frame.
  const PixelRect box = screen_rect({all[0]}, Eigen::Isometry3d::Identity(), k, 0);
  EXPECT_LT((box.u1 - box.u0) * (box.v1 - box.v0), k.width * k.height / 2);
  // A box wholly outside the frame (a table below it, reaching behind the lens)
  // does not widen the rect.
  Primitive below = all[2];
  below.pos.y() = 2.0;
  below.half.y() = 0.01;
  EXPECT_TRUE(screen_rect({below}, Eigen::Isometry3d::Identity(), k, 0).empty());
  const PixelRect both = screen_rect({all[0], below}, Eigen::Isometry3d::Identity(), k, 0);
  EXPECT_EQ(both.v1, box.v1);
  EXPECT_EQ(both.u0, box.u0);
  // Behind the camera: nothing to cast.
  Primitive behind = all[0];
  behind.pos.z() = -0.3;
  EXPECT_TRUE(screen_rect({behind}, Eigen::Isometry3d::Identity(), k, 0).empty());
}

TEST(ColorCameraTest, RayDirectionsAreEigensNormalisedRaysBitForBit) {
  // The 2 MP camera, turned every which way: every pixel's direction is the
  // very double of the Eigen expression the renderer used per pixel before.
  const ColorCameraModel model;
  const Pinhole& k = model.k;
  std::vector<double> dx(k.width), dy(k.width), dz(k.width);
  int differ = 0;
  for (int turn = 0; turn < 6; ++turn) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(0.3 + turn, -0.7 * turn, 0.5, 1.1 - 0.4 * turn).normalized().matrix();
    for (int v = turn; v < k.height; v += 5) {
      const int u0 = turn * 7;
      ray_directions(R, k, v, u0, k.width - u0, dx.data(), dy.data(), dz.data());
      for (int u = u0; u < k.width; ++u) {
        const Eigen::Vector3d d =
            (R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)).normalized();
        differ += d.x() != dx[u - u0] || d.y() != dy[u - u0] || d.z() != dz[u - u0];
      }
    }
  }
  EXPECT_EQ(differ, 0);
}

TEST(ColorCameraTest, CropIsTheWholeFramesPixelsWhereItLies) {
  const Catalogue cat = Catalogue::load(Catalogue::default_path());
  const std::vector<Primitive> prims = crop_scene(cat);
  ColorCameraModel model;
  model.k = Pinhole{400, 300, 325, 325, 199.5, 149.5};
  // With the noise on: it is keyed per pixel, so the crop's noise is the frame's.
  ColorImage full, crop;
  const NoiseKey key{5, 3};
  ColorCamera(Eigen::Isometry3d::Identity(), model).render({prims[0], prims[1]}, key, &full);
  model.crop = true;
  ColorCamera(Eigen::Isometry3d::Identity(), model).render({prims[0], prims[1]}, key, &crop);
  ASSERT_EQ(full.width, 400);
  ASSERT_EQ(full.height, 300);
  EXPECT_LT(crop.width * crop.height, full.width * full.height);
  ASSERT_LE(crop.x0 + crop.width, full.width);
  ASSERT_LE(crop.y0 + crop.height, full.height);
  int differ = 0;
  for (int v = 0; v < crop.height; ++v)
    for (int i = 0; i < crop.width * 3; ++i)
      differ += crop.rgb[(static_cast<size_t>(v) * crop.width) * 3 + i] !=
                full.rgb[(static_cast<size_t>(v + crop.y0) * full.width + crop.x0) * 3 + i];
  EXPECT_EQ(differ, 0);
}

TEST(RayCasterTest, CompoundItemsAreSeenPartByPartWithTheLabelOnItsPart) {
  const Catalogue cat = Catalogue::load(CHECKOUT_ROBOT_SIM_NOVEL_ITEMS);
  World w(cat, {cat.index_of("mug")});
  const double zc = 0.0475;  // standing on the table
  w.set_item_pose(0, make_pose({0.6, 0, zc}, Eigen::Quaterniond::Identity()));
  const std::vector<Primitive> prims = primitives_of(w);
  int parts = 0, labelled = 0;
  for (const Primitive& p : prims) {
    if (p.part != Part::kItem) continue;
    ++parts;
    labelled += p.label != nullptr;
  }
  EXPECT_EQ(parts, 4);  // body and the handle's three bars
  EXPECT_EQ(labelled, 1);
  // Straight down onto the handle's outer bar: its top, 35 mm above the mug's centre.
  Hit hit;
  ASSERT_TRUE(cast_ray(prims, {0.66, 0, 0.5}, {0, 0, -1}, 1.0, &hit));
  EXPECT_EQ(prims[hit.prim].item, 0);
  EXPECT_NEAR(0.5 - hit.t, zc + 0.035, 1e-6);
  // Sideways through the hole between handle and body: nothing.
  EXPECT_FALSE(cast_ray(prims, {0.647, -0.5, zc}, {0, 1, 0}, 1.0, &hit));
  // And through the body beside it: the mug.
  ASSERT_TRUE(cast_ray(prims, {0.6, -0.5, zc}, {0, 1, 0}, 1.0, &hit));
  EXPECT_NEAR(hit.t, 0.5 - 0.04, 1e-6);
}

}  // namespace
}  // namespace checkout::robot_sim
