#include "renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace ella::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFloorM = 3.5;     // storey height, for window rows
constexpr double kItemSideM = 0.3;  // a lying item is drawn as a small box
constexpr uint8_t kGrass = 0, kRoad = 1, kSidewalk = 2;

// Ray-box test in parameter t with the ray's precomputed inverse direction; returns the entry and
// exit and the axes they happen on.
bool BoxHit(const double o[3], const double inv[3], const double lo[3], const double hi[3],
            double& t_in, double& t_out, int& axis_in, int& axis_out) {
  t_in = -kInf;
  t_out = kInf;
  axis_in = axis_out = 0;
  for (int a = 0; a < 3; ++a) {
    double t0 = (lo[a] - o[a]) * inv[a], t1 = (hi[a] - o[a]) * inv[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_in) t_in = t0, axis_in = a;
    if (t1 < t_out) t_out = t1, axis_out = a;
    if (t_in > t_out) return false;
  }
  return t_out > 0;
}

// floor for values well inside int's range, without a libm call on baseline x86-64.
int FastFloor(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}

// x mod period in [0, period), without libm's exact (and slow) fmod.
double Mod(double x, double period) { return x - period * FastFloor(x / period); }

// Brightness in fixed point: shading runs once per pixel.
Rgb Scale(const Rgb& c, double s) {
  const int f = static_cast<int>(s * 256);
  auto ch = [&](int i) { return static_cast<uint8_t>(std::min(255, (c[i] * f) >> 8)); };
  return {ch(0), ch(1), ch(2)};
}

Rgb ItemColour(const std::string& name) {
  uint32_t h = 2166136261u;
  for (unsigned char ch : name) h = (h ^ ch) * 16777619u;
  return {static_cast<uint8_t>(80 + h % 170), static_cast<uint8_t>(80 + (h >> 8) % 170),
          static_cast<uint8_t>(80 + (h >> 16) % 170)};
}

// Windows per facade pattern at wall coordinates (s along the wall, z up).
bool Window(int facade, double s, double z) {
  const double fz = Mod(z, kFloorM);
  switch (facade) {
    case 0:  // punched windows every 3 m
      return fz > 1.0 && fz < 2.4 && Mod(s, 3.0) < 1.3;
    case 1:  // ribbon windows along each storey
      return fz > 1.1 && fz < 2.7;
    case 2:  // tall narrow windows every 2 m
      return fz > 0.7 && fz < 3.0 && Mod(s, 2.0) < 0.6;
    default:  // brick courses with sparse windows
      return fz > 1.0 && fz < 2.2 && Mod(s, 5.0) < 1.0;
  }
}

}  // namespace

struct Renderer::Ray {
  double o[3];
  double d[3];
  double inv[3];  // 1 / d, with zero components nudged so that it stays finite
  int u = 0;      // the pixel, to skip dynamic objects whose rectangle misses it
  int v = 0;
};

struct Renderer::Hit {
  enum Kind { kSky, kGround, kWall, kRoof, kInterior, kAgent, kAgentTop, kItem };
  double t = kInf;
  Kind kind = kSky;
  int index = 0;  // building, agent or item (index into world items)
  int axis = 0;   // the face's axis for boxes
};

struct Renderer::Dynamic {
  bool agent = true;
  int index = 0;
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // pixel rectangle it can cover
  double lo[3], hi[3];
};

absl::Status ValidateCamera(const CameraConfig& camera) {
  if (camera.width < 1 || camera.width > 1024)
    return absl::InvalidArgumentError("camera.width: expected 1..1024");
  if (camera.height < 1 || camera.height > 1024)
    return absl::InvalidArgumentError("camera.height: expected 1..1024");
  if (!(camera.fov_deg > 0 && camera.fov_deg < 180))
    return absl::InvalidArgumentError("camera.fov_deg: expected (0, 180)");
  if (!(camera.pitch_deg >= -89 && camera.pitch_deg <= 89))
    return absl::InvalidArgumentError("camera.pitch_deg: expected [-89, 89]");
  return absl::OkStatus();
}

Renderer::Renderer(const World& world) : world_(world) {
  const Town& town = world.town();
  for (const Building& b : town.buildings) {
    max_height_m_ = std::max(max_height_m_, b.height_m);
    boxes_.push_back({{b.footprint.min.x, b.footprint.min.y, 0},
                      {b.footprint.max.x, b.footprint.max.y, b.height_m}});
  }
  ground_side_ = static_cast<int>(std::ceil(town.size_m));
  ground_.assign(static_cast<size_t>(ground_side_) * ground_side_, kGrass);
  for (const Street& s : town.streets) {
    const double reach = s.width_m / 2 + 2.5;
    const int x0 = std::max(0, static_cast<int>(std::min(s.from.x, s.to.x) - reach));
    const int x1 = std::min(ground_side_ - 1, static_cast<int>(std::max(s.from.x, s.to.x) + reach));
    const int y0 = std::max(0, static_cast<int>(std::min(s.from.y, s.to.y) - reach));
    const int y1 = std::min(ground_side_ - 1, static_cast<int>(std::max(s.from.y, s.to.y) + reach));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double d = SegmentDistance({x + 0.5, y + 0.5}, s.from, s.to);
        uint8_t& cell = ground_[static_cast<size_t>(y) * ground_side_ + x];
        if (d <= s.width_m / 2)
          cell = kRoad;
        else if (d <= reach && cell == kGrass)
          cell = kSidewalk;
      }
  }
}

uint8_t Renderer::GroundType(double x, double y) const {
  const int gx = static_cast<int>(x), gy = static_cast<int>(y);
  if (x < 0 || y < 0 || gx >= ground_side_ || gy >= ground_side_) return kGrass;
  return ground_[static_cast<size_t>(gy) * ground_side_ + gx];
}

void Renderer::TraceOutdoor(const Ray& ray, const std::vector<Dynamic>& dynamic, Hit& hit) const {
  if (ray.d[2] < 0) hit = {-ray.o[2] / ray.d[2], Hit::kGround, 0, 2};
  double limit = hit.t;
  if (ray.d[2] > 0) limit = std::min(limit, (max_height_m_ - ray.o[2]) / ray.d[2]);
  // March the building grid's cells along the ray (Amanatides and Woo).
  const BuildingGrid& grid = world_.buildings();
  const double c = grid.cell_m();
  int cx = FastFloor(ray.o[0] / c), cy = FastFloor(ray.o[1] / c);
  const int sx = ray.d[0] > 0 ? 1 : -1, sy = ray.d[1] > 0 ? 1 : -1;
  double tx = ((cx + (sx > 0)) * c - ray.o[0]) * ray.inv[0];
  double ty = ((cy + (sy > 0)) * c - ray.o[1]) * ray.inv[1];
  const double dtx = c * std::fabs(ray.inv[0]), dty = c * std::fabs(ray.inv[1]);
  double cell_entry = 0;
  while (cx >= 0 && cy >= 0 && cx < grid.side() && cy < grid.side()) {
    const double cell_exit = std::min(tx, ty);
    // The ray's lowest point in this cell; above the cell's tallest building it can hit none.
    const double lowest = ray.o[2] + ray.d[2] * (ray.d[2] > 0 ? cell_entry : cell_exit);
    if (lowest <= grid.MaxHeight(cx, cy))
      for (int b : grid.At(cx, cy)) {
        const Box& box = boxes_[b];
        double t_in, t_out;
        int axis_in, axis_out;
        if (BoxHit(ray.o, ray.inv, box.lo, box.hi, t_in, t_out, axis_in, axis_out) && t_in > 0 &&
            t_in < hit.t)
          hit = {t_in, axis_in == 2 ? Hit::kRoof : Hit::kWall, b, axis_in};
      }
    if (hit.t <= cell_exit || cell_exit > limit) break;
    cell_entry = cell_exit;
    if (tx < ty)
      tx += dtx, cx += sx;
    else
      ty += dty, cy += sy;
  }
  TraceDynamic(ray, dynamic, hit);
}

void Renderer::TraceIndoor(const Ray& ray, int building, const std::vector<Dynamic>& dynamic,
                           Hit& hit) const {
  const Building& b = world_.town().buildings[building];
  const double lo[3] = {b.footprint.min.x, b.footprint.min.y, 0};
  const double hi[3] = {b.footprint.max.x, b.footprint.max.y, std::min(b.height_m, kFloorM)};
  double t_in, t_out;
  int axis_in, axis_out;
  if (BoxHit(ray.o, ray.inv, lo, hi, t_in, t_out, axis_in, axis_out))
    hit = {t_out, Hit::kInterior, building, axis_out};
  TraceDynamic(ray, dynamic, hit);
}

void Renderer::TraceDynamic(const Ray& ray, const std::vector<Dynamic>& dynamic, Hit& hit) const {
  for (const Dynamic& object : dynamic) {
    if (ray.u < object.u0 || ray.u > object.u1 || ray.v < object.v0 || ray.v > object.v1) continue;
    if (object.agent) {
      const Agent& a = world_.agents()[object.index];
      const double r = world_.config().body_radius_m, h = world_.config().body_height_m;
      const double ox = ray.o[0] - a.position.x, oy = ray.o[1] - a.position.y;
      const double qa = ray.d[0] * ray.d[0] + ray.d[1] * ray.d[1];
      const double qb = 2 * (ox * ray.d[0] + oy * ray.d[1]), qc = ox * ox + oy * oy - r * r;
      const double disc = qb * qb - 4 * qa * qc;
      if (qa > 0 && disc >= 0) {
        const double t = (-qb - std::sqrt(disc)) / (2 * qa);
        const double z = ray.o[2] + t * ray.d[2];
        if (t > 0 && t < hit.t && z >= 0 && z <= h) {
          hit = {t, Hit::kAgent, object.index, 0};
          continue;
        }
      }
      if (ray.d[2] < 0) {
        const double t = (h - ray.o[2]) / ray.d[2];
        const double px = ox + t * ray.d[0], py = oy + t * ray.d[1];
        if (t > 0 && t < hit.t && px * px + py * py <= r * r)
          hit = {t, Hit::kAgentTop, object.index, 2};
      }
    } else {
      double t_in, t_out;
      int axis_in, axis_out;
      if (BoxHit(ray.o, ray.inv, object.lo, object.hi, t_in, t_out, axis_in, axis_out) &&
          t_in > 0 && t_in < hit.t)
        hit = {t_in, Hit::kItem, object.index, axis_in};
    }
  }
}

void Renderer::Shade(const Ray& ray, const Hit& hit, uint8_t* rgb) const {
  const Town& town = world_.town();
  const double p[3] = {ray.o[0] + hit.t * ray.d[0], ray.o[1] + hit.t * ray.d[1],
                       ray.o[2] + hit.t * ray.d[2]};
  // Lambert under a fixed sun, so faces of a box differ in brightness.
  auto lit = [&](int axis, double sign) {
    static constexpr double kSun[3] = {0.42, 0.28, 0.86};
    return 0.6 + 0.4 * std::max(0.0, kSun[axis] * sign);
  };
  Rgb c{0, 0, 0};
  switch (hit.kind) {
    case Hit::kSky: {
      const double up = std::clamp(
          ray.d[2] / std::sqrt(ray.d[0] * ray.d[0] + ray.d[1] * ray.d[1] + ray.d[2] * ray.d[2]),
          0.0, 1.0);
      c = {static_cast<uint8_t>(150 - 80 * up), static_cast<uint8_t>(195 - 75 * up),
           static_cast<uint8_t>(240 - 30 * up)};
      break;
    }
    case Hit::kGround: {
      // Lit from above; a checkered grass texture gives the ground some structure to track.
      static const Rgb kGroundColours[3][2] = {
          {Scale({96, 142, 72}, 0.944), Scale({96, 142, 72}, 0.944 * 0.92)},
          {Scale({72, 72, 78}, 0.944), Scale({72, 72, 78}, 0.944)},
          {Scale({165, 162, 155}, 0.944), Scale({165, 162, 155}, 0.944)}};
      const uint8_t type = GroundType(p[0], p[1]);
      c = kGroundColours[type][(static_cast<int>(p[0] * 2) ^ static_cast<int>(p[1] * 2)) & 1];
      break;
    }
    case Hit::kWall:
    case Hit::kRoof: {
      const Building& b = town.buildings[hit.index];
      if (hit.kind == Hit::kRoof) {
        c = Scale(b.colour, 0.55);
        break;
      }
      const double s = hit.axis == 0 ? p[1] : p[0];
      const double sign = ray.d[hit.axis] > 0 ? -1 : 1;
      c = b.colour;
      const double wall = hit.axis == 0 ? (sign > 0 ? b.footprint.max.x : b.footprint.min.x)
                                        : (sign > 0 ? b.footprint.max.y : b.footprint.min.y);
      const double entrance_off = hit.axis == 0 ? b.entrance.x - wall : b.entrance.y - wall;
      const double entrance_s = hit.axis == 0 ? b.entrance.y : b.entrance.x;
      const bool entrance_face = std::fabs(entrance_off) < 1.5 && entrance_off * sign > 0;
      if (entrance_face && std::fabs(s - entrance_s) < 0.8 && p[2] < 2.2) {
        c = {70, 45, 30};
      } else if (entrance_face && b.place >= 0 && std::fabs(s - entrance_s) < 3 && p[2] > 2.5 &&
                 p[2] < 3.2) {
        c = PlaceTypeColour(town.places[b.place].type);
      } else if (Window(b.facade, s - (hit.axis == 0 ? b.footprint.min.y : b.footprint.min.x),
                        p[2])) {
        c = {60, 80, 105};
      } else if (b.facade == 3 && Mod(p[2], 0.5) < 0.06) {
        c = Scale(c, 0.8);
      }
      c = Scale(c, lit(hit.axis, sign));
      break;
    }
    case Hit::kInterior: {
      const Building& b = town.buildings[hit.index];
      if (hit.axis == 2)
        c = ray.d[2] < 0 ? Rgb{168, 138, 100} : Rgb{235, 235, 230};
      else
        c = Scale(Rgb{static_cast<uint8_t>(128 + b.colour[0] / 2),
                      static_cast<uint8_t>(128 + b.colour[1] / 2),
                      static_cast<uint8_t>(128 + b.colour[2] / 2)},
                  hit.axis == 0 ? 0.95 : 0.85);
      break;
    }
    case Hit::kAgent:
    case Hit::kAgentTop: {
      const Character& ch = town.characters[hit.index];
      if (hit.kind == Hit::kAgentTop)
        c = {50, 35, 25};
      else if (p[2] < 0.85)
        c = ch.trousers;
      else if (p[2] < 1.45)
        c = ch.shirt;
      else
        c = {222, 184, 150};
      break;
    }
    case Hit::kItem:
      c = Scale(ItemColour(world_.items()[hit.index].name),
                lit(hit.axis, ray.d[hit.axis] > 0 ? -1 : 1));
      break;
  }
  rgb[0] = c[0];
  rgb[1] = c[1];
  rgb[2] = c[2];
}

Frame Renderer::Render(int agent_index, const CameraConfig& camera) const {
  const Agent& me = world_.agents()[agent_index];
  Frame frame;
  frame.width = camera.width;
  frame.height = camera.height;
  frame.fov_deg = camera.fov_deg;
  const double yaw = Radians(me.yaw_deg), pitch = Radians(camera.pitch_deg);
  // Camera axes in the world (OpenCV: x right, y down, z forward).
  const double f[3] = {std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                       std::sin(pitch)};
  const double r[3] = {std::sin(yaw), -std::cos(yaw), 0};
  const double d[3] = {-f[2] * r[1], f[2] * r[0], f[0] * r[1] - f[1] * r[0]};
  const double eye[3] = {me.position.x, me.position.y, world_.config().eye_height_m};
  for (int row = 0; row < 3; ++row) {
    frame.extrinsics[row * 4 + 0] = r[row];
    frame.extrinsics[row * 4 + 1] = d[row];
    frame.extrinsics[row * 4 + 2] = f[row];
    frame.extrinsics[row * 4 + 3] = eye[row];
  }
  frame.extrinsics[15] = 1;
  const double focal = (camera.height / 2.0) / std::tan(Radians(camera.fov_deg) / 2);
  const double cx = camera.width / 2.0, cy = camera.height / 2.0;

  // Agents and items in the same space as the camera, each with the pixels it may cover.
  std::vector<Dynamic> dynamic;
  auto add = [&](bool is_agent, int index, const double lo[3], const double hi[3]) {
    Dynamic object{is_agent,      index, camera.width,          -1,
                   camera.height, -1,    {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    bool behind = false;
    for (int corner = 0; corner < 8; ++corner) {
      const double q[3] = {(corner & 1 ? hi[0] : lo[0]) - eye[0],
                           (corner & 2 ? hi[1] : lo[1]) - eye[1],
                           (corner & 4 ? hi[2] : lo[2]) - eye[2]};
      const double zc = f[0] * q[0] + f[1] * q[1] + f[2] * q[2];
      if (zc < 0.05) {
        behind = true;
        continue;
      }
      const double u = focal * (r[0] * q[0] + r[1] * q[1]) / zc + cx;
      const double v = focal * (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / zc + cy;
      object.u0 = std::min(object.u0, static_cast<int>(std::floor(u)) - 1);
      object.u1 = std::max(object.u1, static_cast<int>(std::ceil(u)) + 1);
      object.v0 = std::min(object.v0, static_cast<int>(std::floor(v)) - 1);
      object.v1 = std::max(object.v1, static_cast<int>(std::ceil(v)) + 1);
    }
    if (behind) {
      // Straddling the camera plane: could be anywhere in the image.
      const double dist = std::hypot((lo[0] + hi[0]) / 2 - eye[0], (lo[1] + hi[1]) / 2 - eye[1]);
      if (dist > 3) return;
      object.u0 = object.v0 = 0;
      object.u1 = camera.width;
      object.v1 = camera.height;
    }
    if (object.u1 < 0 || object.v1 < 0 || object.u0 >= camera.width || object.v0 >= camera.height)
      return;
    dynamic.push_back(object);
  };
  const auto& agents = world_.agents();
  const double radius = world_.config().body_radius_m;
  for (size_t i = 0; i < agents.size(); ++i) {
    const Agent& other = agents[i];
    if (static_cast<int>(i) == agent_index || other.place != me.place) continue;
    if (Distance(other.position, me.position) > camera.max_distance_m) continue;
    const double lo[3] = {other.position.x - radius, other.position.y - radius, 0};
    const double hi[3] = {other.position.x + radius, other.position.y + radius,
                          world_.config().body_height_m};
    add(true, static_cast<int>(i), lo, hi);
  }
  const auto& items = world_.items();
  for (size_t i = 0; i < items.size(); ++i) {
    if (items[i].place != me.place) continue;
    const double h = kItemSideM / 2;
    const double lo[3] = {items[i].position.x - h, items[i].position.y - h, 0};
    const double hi[3] = {items[i].position.x + h, items[i].position.y + h, kItemSideM};
    add(false, static_cast<int>(i), lo, hi);
  }

  const size_t pixels = static_cast<size_t>(camera.width) * camera.height;
  if (camera.rgb) frame.rgb.resize(pixels * 3);
  if (camera.depth) frame.depth.resize(pixels);
  if (camera.segmentation) frame.segmentation.resize(pixels);
  const int indoor_building = me.place >= 0 ? world_.town().places[me.place].building : -1;
  Ray ray{};
  for (int k = 0; k < 3; ++k) ray.o[k] = eye[k];
  std::vector<Dynamic> row_dynamic;  // the objects whose rectangle covers this row
  for (int v = 0; v < camera.height; ++v) {
    const double b = (v + 0.5 - cy) / focal;
    row_dynamic.clear();
    for (const Dynamic& object : dynamic)
      if (v >= object.v0 && v <= object.v1) row_dynamic.push_back(object);
    for (int u = 0; u < camera.width; ++u) {
      const double a = (u + 0.5 - cx) / focal;
      // Not normalised: the camera-z component is 1, so the ray parameter is the z-depth.
      for (int k = 0; k < 3; ++k) {
        ray.d[k] = f[k] + a * r[k] + b * d[k];
        ray.inv[k] = 1.0 / (ray.d[k] != 0 ? ray.d[k] : 1e-30);
      }
      ray.u = u;
      ray.v = v;
      Hit hit;
      if (indoor_building >= 0)
        TraceIndoor(ray, indoor_building, row_dynamic, hit);
      else
        TraceOutdoor(ray, row_dynamic, hit);
      if (hit.t > camera.max_distance_m) hit = Hit{};
      const size_t i = static_cast<size_t>(v) * camera.width + u;
      if (camera.rgb) Shade(ray, hit, &frame.rgb[i * 3]);
      if (camera.depth) frame.depth[i] = hit.kind == Hit::kSky ? 0.0f : static_cast<float>(hit.t);
      if (camera.segmentation) {
        int32_t id = 0;
        switch (hit.kind) {
          case Hit::kSky:
            break;
          case Hit::kGround:
            id = GroundType(ray.o[0] + hit.t * ray.d[0], ray.o[1] + hit.t * ray.d[1]) == kRoad
                     ? SegmentIds::kStreet
                     : SegmentIds::kGround;
            break;
          case Hit::kWall:
          case Hit::kRoof:
          case Hit::kInterior:
            id = SegmentIds::Building(hit.index);
            break;
          case Hit::kAgent:
          case Hit::kAgentTop:
            id = SegmentIds::Agent(hit.index);
            break;
          case Hit::kItem:
            id = SegmentIds::Item(world_.items()[hit.index].id);
            break;
        }
        frame.segmentation[i] = id;
      }
    }
  }
  return frame;
}

std::vector<SegmentLabel> Renderer::Labels(const Frame& frame) const {
  // Few distinct ids per frame and long runs of each: skip repeats, then sort the handful.
  std::vector<int32_t> ids;
  int32_t last = -1;
  for (int32_t id : frame.segmentation) {
    if (id == last) continue;
    last = id;
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  const Town& town = world_.town();
  std::vector<SegmentLabel> labels;
  for (int32_t id : ids) {
    if (id == 0) continue;
    if (id == SegmentIds::kGround)
      labels.push_back({id, "ground", "ground"});
    else if (id == SegmentIds::kStreet)
      labels.push_back({id, "street", "street"});
    else if (id >= SegmentIds::Item(0)) {
      std::string name = "item";
      for (const LyingItem& item : world_.items())
        if (SegmentIds::Item(item.id) == id) name = item.name;
      labels.push_back({id, "item", name});
    } else if (id >= SegmentIds::Building(0)) {
      labels.push_back({id, "building", town.buildings[id - SegmentIds::Building(0)].name});
    } else {
      labels.push_back({id, "agent", town.characters[id - SegmentIds::Agent(0)].name});
    }
  }
  return labels;
}

}  // namespace ella::sim
