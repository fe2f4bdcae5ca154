#ifndef CHECKOUT_ROBOT_SIM_CATALOGUE_H_
#define CHECKOUT_ROBOT_SIM_CATALOGUE_H_

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace checkout::robot_sim {

enum class Shape { kBox, kCylinder, kCapsule };

/// Where the barcode label sits on an item. Boxes: one face (+x, -x, +y, -y, +z, -z
/// of the item's own frame), bars along the face's longer edge. Cylinders: wrapped
/// around the side ("side"), centred on the local +x direction, or flat on an end
/// disc ("+z" / "-z", bars along the local y). Capsules: the side only. A wrapped
/// label's bars run parallel to the axis ("picket fence"), or with
/// "orientation": "ladder" across it, the symbol running along the axis: how a
/// small-diameter tube or bottle is printed, whose curvature a picket-fence
/// symbol could not span (GS1 General Specifications, symbol placement).
struct Label {
  int axis = 0;  ///< face normal axis 0, 1, 2 (boxes; 2 for a cylinder's end disc)
  int sign = 1;  ///< +1 or -1 (boxes and end discs)
  bool wrapped = false;
  bool ladder = false;  ///< wrapped only: bars across the axis
  double module_m = 0.00033;
  double bar_height_m = 0.02285;
  std::vector<bool> modules;  ///< the symbol's 95 modules, true = dark bar
};

/// One solid of an item (one MuJoCo geom), in the item's own frame.
struct ItemPart {
  Shape shape = Shape::kBox;
  /// MuJoCo geom size: box half extents; cylinder/capsule (radius, half-length of
  /// the cylindrical part, unused).
  std::array<double, 3> half{};
  std::array<double, 3> pos{};            ///< centre in the item frame
  std::array<double, 4> quat{1, 0, 0, 0};  ///< (w, x, y, z): the part's z axis = its "axis"
  double mass_kg = 0;                     ///< the item's mass shared by volume
  double volume() const;
  double bounding_radius() const;  ///< about the part's own centre
};

/// One item of the catalogue (see items.json for units). Simple items are one
/// part; "compound" items (a bottle with a neck, a box with a hanging tab) several.
struct Item {
  std::string name, display_name;
  /// The first part's shape and size (what resting poses are drawn for).
  Shape shape = Shape::kBox;
  std::array<double, 3> half{};
  std::vector<ItemPart> parts;  ///< at least one; parts[label_part] carries the label
  int label_part = 0;
  double mass_kg = 0, friction = 0.5;
  std::array<double, 3> color{};  ///< albedo 0..1
  std::string gtin14;             ///< right-justified 14 digits
  std::string symbology;          ///< "EAN-13" or "UPC-A"
  std::string code;               ///< digits as printed (13 or 12)
  Label label;
  long price_cents = 0;
  /// The pack's sides in whole mm as a product master lists them ("pack_mm"; zeros
  /// when absent): what the checkout's ledger is given, not what the physics uses.
  std::array<int, 3> pack_mm{};
  /// Radius of the sphere around the item frame's origin that holds the whole item.
  double bounding_radius() const;
  /// The sides (m) of the smallest box along the item frame's axes that holds it.
  std::array<double, 3> extent_m() const;
};

/// True when `digits` (8, 12, 13 or 14 digits) carries a correct GS1 mod-10 check digit.
bool gtin_check_ok(std::string_view digits);

/// The item catalogue, read from a JSON data file.
class Catalogue {
 public:
  /// Reads the catalogue.
  /// @throws std::runtime_error naming the file and the bad field (bad GTIN, shape, ...).
  static Catalogue load(const std::string& path);
  /// items.json next to the plugin sources (compiled-in path), or $CHECKOUT_SIM_ITEMS.
  static std::string default_path();

  const std::vector<Item>& items() const { return items_; }
  /// @throws std::invalid_argument when no item has that name.
  const Item& find(std::string_view name) const;
  int index_of(std::string_view name) const;  ///< -1 when absent

 private:
  std::vector<Item> items_;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_CATALOGUE_H_
