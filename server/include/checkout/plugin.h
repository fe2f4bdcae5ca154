/* checkoutd plugin SDK: the only types that cross a plugin boundary.
 *
 * A plugin is a shared library that exports one C function,
 *
 *     const checkout_plugin* checkout_plugin_entry(uint32_t host_abi_major);
 *
 * returning a static descriptor. The host loads the library with
 * dlopen(RTLD_NOW | RTLD_LOCAL), calls the entry point, checks abi_major, kind and
 * struct_size, then calls create(). Nothing but plain C types crosses the boundary:
 * no exceptions (a plugin must catch everything; see plugin_guard.h), no STL types,
 * no ownership transfer. Memory a plugin hands out (frames, images, strings) stays
 * owned by the plugin and is valid until the next call on the same instance.
 *
 * Threading: the host calls one instance from one thread at a time. Different
 * instances may be used from different threads concurrently.
 *
 * Units and frames (everywhere in this header):
 *   - lengths in metres, angles in radians, time in nanoseconds;
 *   - camera optical frame: x right, y down, z forward (out of the lens);
 *   - robot base frame: x forward, y left, z up, origin on the table surface
 *     under the robot; a pose maps its own frame into the base frame;
 *   - quaternions are (w, x, y, z), unit norm;
 *   - images are row-major, top-left pixel first; pixel (u, v) = (column, row).
 *
 * Gripper frame (a grasp's orientation): x = approach direction (from palm toward
 * the fingertips, i.e. the direction the hand moves to close on the item),
 * y = closing direction (from contact[0] toward contact[1]), z = x cross y.
 */
#ifndef CHECKOUT_PLUGIN_H_
#define CHECKOUT_PLUGIN_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped when a change breaks binary compatibility; the host refuses a mismatch. */
#define CHECKOUT_ABI_MAJOR 1u
/* Bumped when fields or operations are appended; older minors still load.
 * 1.1: checkout_gripper_signals, checkout_robot_driver_ops.gripper_signals and
 *      CHECKOUT_GRASP_UNJUDGED; table_empty deprecated. The host reads an appended
 *      operation only from a plugin whose abi_minor says it has it.
 * 1.2: checkout_push and checkout_robot_driver_ops.push (separate touching items
 *      when nothing on the table is graspable).
 * 1.3: present()'s CHECKOUT_PRESENT_TILTED (a third presentation, between the
 *      upright one and the flip).
 * 1.4: checkout_robot_driver_ops.set_grip_force (hold a lifted item with a force
 *      from its weight). */
#define CHECKOUT_ABI_MINOR 4u

#define CHECKOUT_ENTRY_SYMBOL "checkout_plugin_entry"

#if defined(__GNUC__)
#define CHECKOUT_EXPORT __attribute__((visibility("default")))
#else
#define CHECKOUT_EXPORT
#endif

/* ---- status codes ------------------------------------------------------- */

/* Every operation returns one of these. On anything but CHECKOUT_OK the plugin's
 * last_error(self) describes what went wrong in one line. */
typedef enum checkout_status {
  CHECKOUT_OK = 0,
  CHECKOUT_ERR_INVALID_ARGUMENT = 1, /* the input was malformed (e.g. all-NaN frame) */
  CHECKOUT_ERR_INTERNAL = 2,         /* a bug or an exception inside the plugin */
  CHECKOUT_ERR_FAULT = 3,            /* robot driver: hardware/sim fault, motion aborted */
  CHECKOUT_ERR_UNSUPPORTED = 4,      /* operation not offered by this plugin */
  CHECKOUT_ERR_CAPACITY = 5          /* output array too small; *count holds the need */
} checkout_status;

typedef enum checkout_plugin_kind {
  CHECKOUT_KIND_GRASP_PLANNER = 1,
  CHECKOUT_KIND_BARCODE_READER = 2,
  CHECKOUT_KIND_ROBOT_DRIVER = 3
} checkout_plugin_kind;

/* ---- geometry and sensor data ------------------------------------------ */

typedef struct checkout_pose {
  double position[3];    /* metres */
  double orientation[4]; /* unit quaternion (w, x, y, z) */
} checkout_pose;

/* Pinhole intrinsics: u = fx * x / z + cx, v = fy * y / z + cy. */
typedef struct checkout_intrinsics {
  double fx, fy, cx, cy;
} checkout_intrinsics;

/* One organized depth frame. */
typedef struct checkout_depth_frame {
  uint32_t width, height;
  /* width*height*3 floats (x, y, z) per pixel in the camera optical frame, metres;
   * NaN in all three where the sensor has no depth. Required. */
  const float* xyz;
  /* width*height grey levels registered to xyz, or NULL. */
  const uint8_t* intensity;
  /* width*height*3 bytes R, G, B registered to xyz, or NULL. */
  const uint8_t* rgb;
  checkout_intrinsics intrinsics;
  /* Camera optical frame in the robot base frame (identity when unknown,
   * e.g. a frame read from a file: then "base frame" = camera frame). */
  checkout_pose camera_pose;
  uint64_t stamp_ns;
} checkout_depth_frame;

typedef enum checkout_pixel_format {
  CHECKOUT_PIXEL_GRAY8 = 1, /* one byte per pixel */
  CHECKOUT_PIXEL_RGB8 = 3   /* three bytes per pixel, R, G, B */
} checkout_pixel_format;

typedef struct checkout_color_image {
  uint32_t width, height;
  uint32_t stride; /* bytes from one row to the next, >= width * format */
  checkout_pixel_format format;
  const uint8_t* data;
} checkout_color_image;

/* A grasp for a parallel-jaw gripper, in the robot base frame. */
typedef struct checkout_grasp {
  checkout_pose pose;     /* gripper frame (see top): position = midpoint of the contacts */
  double approach[3];     /* unit, = pose x axis */
  double closing[3];      /* unit, = pose y axis, from contact[0] to contact[1] */
  double spread;          /* finger opening needed, metres (distance between contacts) */
  double grasp_depth;     /* how far the grasped slice extends toward the palm, metres */
  double score;           /* planner's J_G; higher is better, comparable within one plan */
  double contact[2][3];   /* the two finger contacts, base frame */
  double contact_px[2][2];/* the same contacts in the depth image, (u, v) pixels */
  double pregrasp[3];     /* gripper position backed off along -approach, base frame */
  int32_t collision_free; /* 1 when the gripper boxes clear the scene's points */
} checkout_grasp;

/* ---- barcodes ----------------------------------------------------------- */

typedef enum checkout_read_verdict {
  CHECKOUT_READ_ACCEPTED = 0,    /* valid check digit and confirmed: fit for the ledger */
  CHECKOUT_READ_UNCONFIRMED = 1, /* decoded once, not yet confirmed */
  CHECKOUT_READ_CONFLICT = 2,    /* disagrees with another read of the same image */
  CHECKOUT_READ_BAD_CHECK = 3    /* check digit wrong */
} checkout_read_verdict;

typedef struct checkout_barcode {
  char text[256];         /* decoded text, UTF-8, NUL-terminated */
  char symbology[32];     /* "EAN-13", "EAN-8", "UPC-A", "UPC-E", "DataBar", "DataBarExpanded",
                             "DataBarLimited", "Code128", "GS1-128", "ITF", "ITF-14", ... */
  char gtin14[15];        /* 14 digits with a verified check digit, or "" when none */
  double corners[4][2];   /* (u, v) in the image, clockwise from top-left of the symbol */
  int32_t verdict;        /* checkout_read_verdict */
  int32_t confirmations;  /* number of independent agreeing reads */
} checkout_barcode;

/* ---- robot -------------------------------------------------------------- */

typedef enum checkout_grasp_result {
  CHECKOUT_GRASP_HELD = 0,      /* the item is in the gripper */
  CHECKOUT_GRASP_MISSED = 1,    /* fingers closed on nothing */
  CHECKOUT_GRASP_SLIPPED = 2,   /* held at first, lost during lift, rotation or hold */
  CHECKOUT_GRASP_TWO_ITEMS = 3, /* more than one item came up */
  CHECKOUT_GRASP_COLLISION = 4, /* the hand hit something on approach; motion stopped */
  /* ABI 1.1: the driver does not judge the grasp itself (it reports gripper_signals
   * and leaves held / missed / slipped / two items to the host). */
  CHECKOUT_GRASP_UNJUDGED = 5
} checkout_grasp_result;

typedef struct checkout_grasp_outcome {
  int32_t result;       /* checkout_grasp_result */
  char message[256];    /* human-readable detail, NUL-terminated */
} checkout_grasp_outcome;

/* What a parallel-gripper driver measures (ABI 1.1), as of the end of its last
 * motion operation (execute_grasp, lift, present, place_back, drop_in_bag). The
 * sensors know nothing about items: a pad knows it is pressed, not by what.
 * Pad 0 is the finger at contact[0] of the executed grasp (the gripper frame's -y
 * side), pad 1 the finger at contact[1] (+y side). */

/* Bits of checkout_gripper_signals.measured: which fields the driver fills. A field
 * whose bit is clear is 0 and means "not measured", never "zero". */
#define CHECKOUT_SIGNAL_OPENING 0x1u    /* opening_m, opening_min_m */
#define CHECKOUT_SIGNAL_EFFORT 0x2u     /* effort_n, effort_min_n */
#define CHECKOUT_SIGNAL_PADS 0x4u       /* pad_force_n, pad_force_min_n */
#define CHECKOUT_SIGNAL_WRIST 0x8u      /* wrist_force_n, wrist_force_max_n */

typedef struct checkout_gripper_signals {
  uint32_t measured;         /* CHECKOUT_SIGNAL_* bits */
  /* Distance between the two pads' inner faces now, metres (0 = closed stop). */
  double opening_m;
  /* Smallest opening during the last operation once the fingers had closed (for
   * execute_grasp: = opening_m), metres. A falling opening during lift or present
   * is the item sliding out. */
  double opening_min_m;
  /* Closing force the finger actuators exert now, newtons per finger (absolute). */
  double effort_n;
  /* Smallest effort during the last operation once the fingers had closed, N. */
  double effort_min_n;
  /* Normal force on each pad's inner face now (a fingertip pressure array summed),
   * newtons; [0] = pad 0, [1] = pad 1. */
  double pad_force_n[2];
  /* Smallest pad force during the last operation once the fingers had closed, N. */
  double pad_force_min_n[2];
  /* Force the hand exerts on the wrist's force/torque sensor now, excluding the
   * hand's own weight, robot base frame, newtons (a held item's weight shows as
   * -z). */
  double wrist_force_n[3];
  /* Largest sustained (>= 10 ms) wrist force magnitude during the arm motion of the
   * last operation (for execute_grasp: the approach, before the fingers close), N. */
  double wrist_force_max_n;
  /* 1 when the driver stopped the last motion itself (force limit, tracking error,
   * unreachable or colliding pose), else 0; motion_fault_message says why. */
  int32_t motion_fault;
  char motion_fault_message[160]; /* NUL-terminated, "" when motion_fault = 0 */
} checkout_gripper_signals;

/* A push (ABI 1.2): the empty hand, fingers closed, puts its fingertips down at
 * `start` beside the items, moves them `distance` along `direction` and lifts
 * away. It separates items that touch (so that a grasp fits between them), the
 * way a person nudges a pile apart. The driver chooses the hand's orientation. */
typedef struct checkout_push {
  double start[3];     /* fingertip start, base frame, m; z = height above the table */
  double direction[3]; /* unit and horizontal (z = 0), base frame */
  double distance;     /* how far the fingertips travel, m, > 0 */
} checkout_push;

/* ---- operations per kind ------------------------------------------------ */

typedef struct checkout_grasp_planner_ops {
  /* Plans grasps on one frame, best first. Writes at most `capacity` grasps to
   * `out` and their number to *count (0 = no feasible grasp, which is not an error). */
  checkout_status (*plan)(void* self, const checkout_depth_frame* frame,
                          checkout_grasp* out, uint32_t capacity, uint32_t* count);
} checkout_grasp_planner_ops;

typedef struct checkout_barcode_reader_ops {
  /* Reads every symbol in one image; accepted reads and rejected candidates both,
   * each with its verdict. CHECKOUT_ERR_CAPACITY if more than `capacity`. */
  checkout_status (*read)(void* self, const checkout_color_image* image,
                          checkout_barcode* out, uint32_t capacity, uint32_t* count);
} checkout_barcode_reader_ops;

/* How present() holds the item before the camera. */
typedef enum checkout_presentation {
  /* As grasped: the camera looks across the grasp's approach axis, a wrist roll
   * turns the item about it (the faces beside the pads and at the item's ends). */
  CHECKOUT_PRESENT_UPRIGHT = 0,
  /* Flipped: the fingertips' side of the item faces the camera. */
  CHECKOUT_PRESENT_FLIPPED = 1,
  /* ABI 1.3: the approach axis tilted halfway (45 deg) from upright toward
   * flipped, so that a wrist roll shows the faces between the pads and the
   * fingertips' side: the flanks of a cylinder held across, whose label the pads
   * cover in the upright views and the flip does not face. */
  CHECKOUT_PRESENT_TILTED = 2
} checkout_presentation;

typedef struct checkout_robot_driver_ops {
  /* One depth frame of the table. The frame's buffers stay valid until the next
   * capture_scene or destroy. */
  checkout_status (*capture_scene)(void* self, checkout_depth_frame* out);
  /* Pre-grasp, approach along grasp->approach, close with limited force. */
  checkout_status (*execute_grasp)(void* self, const checkout_grasp* grasp,
                                   checkout_grasp_outcome* out);
  /* Lift the closed gripper clear of the table and check what it holds. */
  checkout_status (*lift)(void* self, checkout_grasp_outcome* out);
  /* Bring the held item before the colour camera with the wrist rolled by
   * `wrist_angle` rad; `flipped` (a checkout_presentation) != 0 first performs the
   * flip manoeuvre that shows the faces hidden at the first grasp; ABI 1.3:
   * CHECKOUT_PRESENT_TILTED, sent only to plugins whose abi_minor >= 3, the pose
   * halfway between the two. The image is valid until the next present.
   * `held` reports whether the item is still in the hand (slip detection). */
  checkout_status (*present)(void* self, double wrist_angle, int32_t flipped,
                             checkout_color_image* image, checkout_grasp_outcome* held);
  /* Put the held item back on the table in a different orientation and release. */
  checkout_status (*place_back)(void* self, checkout_grasp_outcome* out);
  /* Drop the held item in the bag. */
  checkout_status (*drop_in_bag)(void* self);
  /* DEPRECATED (ABI 1.1), for experiments only: *empty = 1 when no item is left in
   * the workspace by the driver's own knowledge. No real robot knows this; the
   * runner decides "table clear" from the depth frame and never calls it. May be
   * NULL. */
  checkout_status (*table_empty)(void* self, int32_t* empty);
  /* Make a new scene; `scene_json` is driver-specific (sim: {"scenario":..,"seed":..}).
   * A real robot returns CHECKOUT_ERR_UNSUPPORTED. */
  checkout_status (*reset_scene)(void* self, const char* scene_json);
  /* JSON object describing the driver's state and faults: {"fault": null|"...", ...}.
   * The string is owned by the plugin, valid until the next call. */
  const char* (*status_json)(void* self);
  /* ABI 1.1 (read only when the plugin's abi_minor >= 1; may be NULL): what the
   * gripper and wrist sensors measured in the last motion operation. */
  checkout_status (*gripper_signals)(void* self, checkout_gripper_signals* out);
  /* ABI 1.2 (read only when the plugin's abi_minor >= 2; may be NULL): a push,
   * with nothing in the hand (else CHECKOUT_ERR_INVALID_ARGUMENT). The driver
   * stops the motion at its force limit or on an unreachable pose and says so in
   * gripper_signals (motion_fault), which is not an error; a fault of the robot
   * is CHECKOUT_ERR_FAULT as for every motion. */
  checkout_status (*push)(void* self, const checkout_push* push);
  /* ABI 1.4 (read only when the plugin's abi_minor >= 4; may be NULL): hold the
   * item in the hand with `newtons` per finger from now until the fingers next
   * open (the next grasp closes with the driver's own force again). The runner
   * sets it after the lift from the weight the wrist felt: an item squeezed with
   * the whole grasp force is crushed (a blister pack) or squeezed out of soft
   * pads while the wrist turns it. The driver clamps the force to what its
   * fingers can do and writes the force it holds with to *applied_n, which
   * gripper_signals' effort_n then reports. Not a motion: the hand stays where it
   * is. CHECKOUT_ERR_INVALID_ARGUMENT when newtons is not finite and > 0 or
   * applied_n is NULL. */
  checkout_status (*set_grip_force)(void* self, double newtons, double* applied_n);
} checkout_robot_driver_ops;

/* ---- the descriptor ----------------------------------------------------- */

typedef struct checkout_plugin {
  uint32_t abi_major;   /* CHECKOUT_ABI_MAJOR the plugin was built with */
  uint32_t abi_minor;   /* CHECKOUT_ABI_MINOR the plugin was built with */
  uint32_t struct_size; /* sizeof(checkout_plugin) as built */
  int32_t kind;         /* checkout_plugin_kind */
  const char* name;     /* short unique name, e.g. "grasp_klingbeil" */
  const char* version;  /* the plugin's own version, e.g. "0.1.0" */

  /* Creates an instance from a JSON object of settings ("{}" = defaults). Returns
   * NULL on failure with a one-line reason in error[0..error_capacity). */
  void* (*create)(const char* config_json, char* error, size_t error_capacity);
  void (*destroy)(void* self);
  /* The reason for the last non-OK status on this instance (never NULL). */
  const char* (*last_error)(void* self);
  /* JSON object with details of the last call (timings per stage, counters), or "{}". */
  const char* (*last_report)(void* self);

  /* Exactly one is non-NULL, the one matching `kind`. */
  const checkout_grasp_planner_ops* grasp_planner;
  const checkout_barcode_reader_ops* barcode_reader;
  const checkout_robot_driver_ops* robot_driver;
} checkout_plugin;

typedef const checkout_plugin* (*checkout_plugin_entry_fn)(uint32_t host_abi_major);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CHECKOUT_PLUGIN_H_ */
