#include "town_map.h"

#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace ella::sim {
namespace {

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }

}  // namespace

absl::Status WriteTownMap(const Town& town, const std::vector<Trajectory>& trajectories,
                          const MapConfig& config, const std::string& png_path) {
  if (!(config.metres_per_pixel >= 0.05 && config.metres_per_pixel <= 10))
    return absl::InvalidArgumentError("metres_per_pixel: expected 0.05..10");
  const int side = static_cast<int>(std::ceil(town.size_m / config.metres_per_pixel));
  const double s = 1 / config.metres_per_pixel;
  // Image rows go down; the town's y goes up.
  auto px = [&](Vec2 p) {
    return cv::Point(static_cast<int>(p.x * s), side - 1 - static_cast<int>(p.y * s));
  };
  cv::Mat image(side, side, CV_8UC3, Bgr({110, 150, 90}));
  for (const Street& street : town.streets)
    cv::line(image, px(street.from), px(street.to), Bgr({90, 90, 95}),
             std::max(1, static_cast<int>(street.width_m * s)), cv::LINE_8);
  for (const Building& b : town.buildings) {
    const Rgb fill = b.place >= 0 ? PlaceTypeColour(town.places[b.place].type) : Rgb{185, 185, 185};
    cv::rectangle(image, px(b.footprint.min), px(b.footprint.max), Bgr(fill), cv::FILLED);
    cv::rectangle(image, px(b.footprint.min), px(b.footprint.max), Bgr({60, 60, 60}), 1);
    if (b.place >= 0)
      cv::circle(image, px(b.entrance), std::max(2, static_cast<int>(s)), Bgr({20, 20, 20}),
                 cv::FILLED);
  }
  for (size_t t = 0; t < trajectories.size(); ++t) {
    const Trajectory& trajectory = trajectories[t];
    const int character = town.FindCharacter(trajectory.agent);
    const Rgb colour = character >= 0 ? town.characters[character].shirt : Rgb{255, 255, 255};
    std::vector<cv::Point> points;
    for (Vec2 p : trajectory.points) points.push_back(px(p));
    if (points.size() >= 2) cv::polylines(image, points, false, Bgr(colour), 2, cv::LINE_AA);
    if (!points.empty()) cv::circle(image, points.back(), 4, Bgr(colour), cv::FILLED);
  }
  if (config.legend) {
    cv::rectangle(image, cv::Point(5, 5), cv::Point(185, 20 + 18 * kPlaceTypeCount),
                  cv::Scalar(255, 255, 255), cv::FILLED);
    for (int i = 0; i < kPlaceTypeCount; ++i) {
      const cv::Point at(12, 14 + 18 * i);
      cv::rectangle(image, at, at + cv::Point(12, 12),
                    Bgr(PlaceTypeColour(static_cast<PlaceType>(i))), cv::FILLED);
      cv::putText(image, PlaceTypeName(static_cast<PlaceType>(i)), at + cv::Point(20, 11),
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  try {
    if (!cv::imwrite(png_path, image)) return absl::UnavailableError("cannot write " + png_path);
  } catch (const cv::Exception& e) {
    return absl::UnavailableError(absl::StrCat("cannot write ", png_path, ": ", e.what()));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Trajectory>> LoadTrajectories(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) return absl::NotFoundError("cannot read " + csv_path);
  std::map<std::string, size_t> index;
  std::vector<Trajectory> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("step,", 0) == 0) continue;
    if (line.empty()) continue;
    std::vector<std::string> fields = absl::StrSplit(line, ',');
    double x, y;
    if (fields.size() < 4 || !absl::SimpleAtod(fields[2], &x) || !absl::SimpleAtod(fields[3], &y))
      return absl::InvalidArgumentError(
          absl::StrCat(csv_path, ":", number, ": expected step,agent,x,y,place"));
    auto [it, added] = index.emplace(fields[1], out.size());
    if (added) out.push_back({fields[1], {}});
    out[it->second].points.push_back({x, y});
  }
  return out;
}

absl::Status WriteRgbPng(const std::vector<uint8_t>& rgb, int width, int height,
                         const std::string& png_path) {
  if (rgb.size() != static_cast<size_t>(width) * height * 3)
    return absl::InvalidArgumentError("rgb: size mismatch");
  cv::Mat image(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(png_path, bgr)) return absl::UnavailableError("cannot write " + png_path);
  return absl::OkStatus();
}

}  // namespace ella::sim
