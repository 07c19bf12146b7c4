// ellactl integrate|places|map|path|objects|regions: an agent's spatial memory for people.
#include <fstream>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "commands.h"
#include "ella/base/status_macros.h"
#include "ella/client/spatial_requests.h"
#include "ella/perception/volume_integrator.h"
#include "frame_input.h"
#include "output.h"
#include "values.h"

namespace ella::tools {
namespace {

namespace v1 = ::ella::memory::v1;

absl::StatusOr<std::string> OneAgent(const cli::Args& args) {
  if (args.positional().size() != 1) return UsageError("expected one AGENT_ID");
  return args.positional()[0];
}

/// "x,y" (a point) or "x0,y0,x1,y1" (a rectangle).
absl::StatusOr<v1::Rect> ParseRect(const std::string& text, const std::string& option) {
  absl::StatusOr<std::vector<float>> v = ParseFloatList(text, option);
  if (!v.ok() || (v->size() != 2 && v->size() != 4)) {
    return UsageError(absl::StrCat("--", option, ": expected x,y or x0,y0,x1,y1"));
  }
  v1::Rect r;
  r.set_min_x((*v)[0]);
  r.set_min_y((*v)[1]);
  r.set_max_x(v->size() == 4 ? (*v)[2] : (*v)[0]);
  r.set_max_y(v->size() == 4 ? (*v)[3] : (*v)[1]);
  return r;
}

absl::StatusOr<v1::PlanPathResponse> Plan(const cli::Args& args, CommandContext& ctx,
                                          const std::string& agent_id) {
  const std::optional<std::string> from = args.Get("from"), to = args.Get("to");
  if (!from || !to) return UsageError("--from X,Y and --to X,Y[,X1,Y1] are required");
  v1::PlanPathRequest request;
  request.set_agent_id(agent_id);
  request.set_place(args.Get("place").value_or(""));
  absl::StatusOr<v1::Vec3> start = ParseLocation(*from, "from");
  if (!start.ok()) return UsageError(start.status().message());
  *request.mutable_start() = *start;
  ASSIGN_OR_RETURN(v1::Rect goal, ParseRect(*to, "to"));
  *request.mutable_goal() = goal;
  if (std::optional<std::string> weight = args.Get("weight")) {
    absl::StatusOr<double> w = ParseDouble(*weight, "weight");
    if (!w.ok()) return UsageError(w.status().message());
    request.set_heuristic_weight(*w);
  }
  return ctx.client->PlanPath(request);
}

absl::Status Places(const cli::Args& args, CommandContext& ctx) {
  ASSIGN_OR_RETURN(std::string agent, OneAgent(args));
  v1::ListPlacesRequest request;
  request.set_agent_id(agent);
  ASSIGN_OR_RETURN(v1::ListPlacesResponse places, ctx.client->ListPlaces(request));
  if (ctx.json) {
    for (const v1::Place& p : places.places()) *ctx.out << ToJsonLine(p) << '\n';
    return absl::OkStatus();
  }
  Table table({"PLACE", "VOXEL_M", "BLOCKS", "VOXELS", "FREE", "OBSTACLE", "BOUNDS"});
  for (const v1::Place& p : places.places()) {
    const v1::Rect& b = p.bounds();
    table.AddRow(
        {p.place().empty() ? "(open space)" : p.place(), absl::StrFormat("%.3f", p.voxel_size_m()),
         absl::StrCat(p.blocks()), absl::StrCat(p.voxels()), absl::StrCat(p.free_cells()),
         absl::StrCat(p.obstacle_cells()),
         p.has_bounds()
             ? absl::StrFormat("%.1f,%.1f .. %.1f,%.1f", b.min_x(), b.min_y(), b.max_x(), b.max_y())
             : "-"});
  }
  table.Print(*ctx.out);
  return absl::OkStatus();
}

absl::Status Map(const cli::Args& args, CommandContext& ctx) {
  ASSIGN_OR_RETURN(std::string agent, OneAgent(args));
  const std::optional<std::string> out = args.Get("png");
  if (!out) return UsageError("--png FILE.png is required");
  v1::GetOccupancyMapRequest request;
  request.set_agent_id(agent);
  request.set_place(args.Get("place").value_or(""));
  request.set_render_png(true);
  if (std::optional<std::string> bounds = args.Get("bounds")) {
    ASSIGN_OR_RETURN(v1::Rect r, ParseRect(*bounds, "bounds"));
    *request.mutable_bounds() = r;
  }
  if (std::optional<std::string> side = args.Get("max-side")) {
    absl::StatusOr<uint64_t> n = ParseUint(*side, "max-side");
    if (!n.ok() || *n == 0 || *n > UINT32_MAX) return UsageError("--max-side: a positive integer");
    request.set_max_side(static_cast<uint32_t>(*n));
  }
  if (args.Has("from") || args.Has("to")) {
    ASSIGN_OR_RETURN(v1::PlanPathResponse path, Plan(args, ctx, agent));
    *request.mutable_path() = path.waypoints();
  }
  ASSIGN_OR_RETURN(v1::GetOccupancyMapResponse map, ctx.client->GetOccupancyMap(request));
  std::ofstream file(*out, std::ios::binary);
  file << map.png();
  if (!file.good()) return absl::UnavailableError(absl::StrCat(*out, ": cannot write"));
  if (ctx.json) {
    v1::GetOccupancyMapResponse summary = map;
    summary.clear_png();
    *ctx.out << ToJsonLine(summary) << '\n';
    return absl::OkStatus();
  }
  *ctx.out << absl::StrFormat(
      "wrote %s: %ux%u cells of %.2f m from (%.1f, %.1f); %u free, %u obstacle cells known\n"
      "colours: red explored, white obstacles, black unknown, green the path\n",
      *out, map.width(), map.height(), map.cell_size_m(), map.origin_x(), map.origin_y(),
      map.free_cells(), map.obstacle_cells());
  return absl::OkStatus();
}

absl::Status Path(const cli::Args& args, CommandContext& ctx) {
  ASSIGN_OR_RETURN(std::string agent, OneAgent(args));
  ASSIGN_OR_RETURN(v1::PlanPathResponse path, Plan(args, ctx, agent));
  if (ctx.json) {
    *ctx.out << ToJsonLine(path) << '\n';
    return absl::OkStatus();
  }
  if (!path.found()) {
    *ctx.out << "no path (" << path.expanded() << " cells expanded)\n";
    return absl::NotFoundError("no path between --from and --to on the known map");
  }
  *ctx.out << absl::StrFormat("%.1f m, cost %.1f, %u cells expanded%s\n", path.length_m(),
                              path.cost(), path.expanded(),
                              path.reused_previous() ? " (previous path kept)" : "");
  for (const v1::Vec3& w : path.waypoints()) *ctx.out << FormatLocation(w) << '\n';
  return absl::OkStatus();
}

absl::Status Objects(const cli::Args& args, CommandContext& ctx) {
  ASSIGN_OR_RETURN(std::string agent, OneAgent(args));
  v1::ListObjectsRequest request;
  request.set_agent_id(agent);
  if (std::optional<std::string> place = args.Get("place")) request.set_place(*place);
  for (const std::string& tag : args.GetAll("tag")) request.add_tags(tag);
  if (std::optional<std::string> near = args.Get("near")) {
    absl::StatusOr<v1::Vec3> p = ParseLocation(*near, "near");
    if (!p.ok()) return UsageError(p.status().message());
    *request.mutable_near() = *p;
  }
  if (std::optional<std::string> radius = args.Get("radius")) {
    absl::StatusOr<double> r = ParseDouble(*radius, "radius");
    if (!r.ok()) return UsageError(r.status().message());
    request.set_radius_m(*r);
  }
  if (std::optional<std::string> limit = args.Get("limit")) {
    absl::StatusOr<uint64_t> n = ParseUint(*limit, "limit");
    if (!n.ok() || *n > UINT32_MAX) return UsageError("--limit: bad value");
    request.set_limit(static_cast<uint32_t>(*n));
  }
  ASSIGN_OR_RETURN(v1::ListObjectsResponse objects, ctx.client->ListObjects(request));
  if (ctx.json) {
    for (v1::SpatialObject o : objects.objects()) {
      o.clear_feature();
      *ctx.out << ToJsonLine(o) << '\n';
    }
    return absl::OkStatus();
  }
  Table table({"ID", "TAG", "PLACE", "CENTROID", "SEEN", "LAST_SEEN"});
  for (const v1::SpatialObject& o : objects.objects()) {
    table.AddRow({absl::StrCat(o.object_id()), o.tag() + (o.dynamic() ? " (dynamic)" : ""),
                  o.place(), FormatLocation(o.centroid()), absl::StrCat(o.observations()),
                  FormatTime(o.last_seen())});
  }
  table.Print(*ctx.out);
  return absl::OkStatus();
}

absl::Status Regions(const cli::Args& args, CommandContext& ctx) {
  ASSIGN_OR_RETURN(std::string agent, OneAgent(args));
  v1::GetRegionsRequest request;
  request.set_agent_id(agent);
  request.set_place(args.Get("place").value_or(""));
  ASSIGN_OR_RETURN(v1::GetRegionsResponse regions, ctx.client->GetRegions(request));
  if (ctx.json) {
    *ctx.out << ToJsonLine(regions) << '\n';
    return absl::OkStatus();
  }
  Table table({"REGION", "CENTER", "BUILDINGS"});
  for (const v1::Region& r : regions.regions()) {
    table.AddRow({absl::StrCat(r.region_id()),
                  absl::StrFormat("%.1f,%.1f", r.center_x(), r.center_y()),
                  absl::StrJoin(r.buildings(), ", ")});
  }
  table.Print(*ctx.out);
  return absl::OkStatus();
}

/// Frames from disk, integrated one by one into the agent's volume grid as the agent itself
/// would: perception here, the voxel delta to the server.
absl::Status Integrate(const cli::Args& args, CommandContext& ctx) {
  if (args.positional().size() < 2) return UsageError("expected AGENT_ID FRAME.json...");
  perception::VolumeIntegrator::Config config;
  if (std::optional<std::string> v = args.Get("voxel-size")) {
    absl::StatusOr<double> size = ParseDouble(*v, "voxel-size");
    if (!size.ok() || *size <= 0) return UsageError("--voxel-size: metres, > 0");
    config.voxel_size_m = *size;
  }
  const std::optional<std::string> place_override = args.Get("place");
  perception::VolumeIntegrator integrator(config);
  const std::string& agent_id = args.positional()[0];
  uint64_t frames = 0, voxels = 0, cells = 0;
  for (size_t i = 1; i < args.positional().size(); ++i) {
    absl::StatusOr<FrameFile> file = ReadFrameFile(args.positional()[i]);
    if (!file.ok()) return UsageError(file.status().message());
    absl::StatusOr<perception::VoxelDelta> delta = integrator.Integrate(file->frame);
    if (!delta.ok())
      return UsageError(absl::StrCat(args.positional()[i], ": ", delta.status().message()));
    absl::StatusOr<v1::IntegrateVoxelsResponse> done = ctx.client->IntegrateVoxels(
        client::IntegrateVoxelsRequestOf(agent_id, place_override.value_or(file->place), *delta));
    if (!done.ok()) {
      return absl::Status(done.status().code(),
                          absl::StrCat(args.positional()[i], " (after ", frames,
                                       " frames stored): ", done.status().message()));
    }
    ++frames;
    voxels += done->voxels_added();
    cells += done->cells_changed();
  }
  if (ctx.json) {
    *ctx.out << nlohmann::json{{"frames", frames}, {"voxelsAdded", voxels}, {"cellsChanged", cells}}
                    .dump()
             << '\n';
  } else {
    *ctx.out << "integrated " << frames << " frames: " << voxels << " new voxels, " << cells
             << " occupancy cells changed\n";
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<Command> SpatialCommands() {
  return {
      {"integrate", "AGENT_ID FRAME.json... [--place P] [--voxel-size 0.1]",
       "put posed RGB-D frames (as `ella-sim run --frames DIR` writes them) into the agent's "
       "volume grid and occupancy map; each frame's own place unless --place",
       cli::OptionSpec{{"place", "voxel-size"}, {}}, Integrate},
      {"places", "AGENT_ID", "the agent's volume grids and occupancy counts, per place",
       cli::OptionSpec{{}, {}}, Places},
      {"map",
       "AGENT_ID --png FILE.png [--place P] [--bounds X0,Y0,X1,Y1] [--max-side N] "
       "[--from X,Y --to X,Y[,X1,Y1] [--weight W]]",
       "render the occupancy map (coloured like the paper's figure), optionally with a path",
       cli::OptionSpec{{"png", "place", "bounds", "max-side", "from", "to", "weight"}, {}}, Map},
      {"path", "AGENT_ID --from X,Y --to X,Y[,X1,Y1] [--place P] [--weight W]",
       "plan a path with A* on the occupancy map to a point or a region (--weight > 1: "
       "weighted A*, faster, at most W times the optimal cost)",
       cli::OptionSpec{{"from", "to", "place", "weight"}, {}}, Path},
      {"objects", "AGENT_ID [--place P] [--tag T]... [--near X,Y[,Z]] [--radius M] [--limit N]",
       "list the agent's objects, nearest first with --near",
       cli::OptionSpec{{"place", "tag", "near", "radius", "limit"}, {}}, Objects},
      {"regions", "AGENT_ID [--place P]",
       "cluster the buildings the agent knows (semantic nodes with a location) into regions",
       cli::OptionSpec{{"place"}, {}}, Regions},
  };
}

}  // namespace ella::tools
