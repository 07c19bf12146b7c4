#include "community_plots.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ella::community {
namespace {

using json = nlohmann::json;

constexpr int kWidth = 960, kHeight = 400;
constexpr int kLeft = 80, kRight = 230, kTop = 56, kBottom = 50;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// Sixteen colours that stay apart on white (BGR); series beyond reuse them.
const cv::Scalar kPalette[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                               {34, 189, 188},  {207, 190, 23}, {0, 0, 128},     {0, 128, 128},
                               {128, 0, 128},   {0, 200, 100},  {200, 100, 0},   {90, 90, 200}};

void Text(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(image, text, at, kFont, scale, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
}

/// 1, 2 or 5 times a power of ten, so that about five ticks span `range`.
double TickStep(double range) {
  const double raw = range / 5;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * power >= raw) return m * power;
  return 10 * power;
}

cv::Mat DrawChart(const Chart& chart) {
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = INFINITY, x1 = -INFINITY, y1 = 0;
  for (const Series& s : chart.series) {
    for (const auto& [x, y] : s.points) {
      x0 = std::min(x0, x), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  x0 = std::min(x0, 0.0);  // time axes start at the run's start
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= 0) y1 = 1;
  y1 *= 1.05;
  const int plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  const auto at = [&](double x, double y) {
    return cv::Point(kLeft + static_cast<int>(std::lround((x - x0) / (x1 - x0) * plot_w)),
                     kTop + plot_h - static_cast<int>(std::lround(y / y1 * plot_h)));
  };
  Text(image, chart.title, {kLeft, 24}, 0.6);
  cv::rectangle(image, {kLeft, kTop}, {kLeft + plot_w, kTop + plot_h}, cv::Scalar(60, 60, 60));
  const double xs = TickStep(x1 - x0), ys = TickStep(y1);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    const cv::Point p = at(x, 0);
    cv::line(image, p, {p.x, kTop}, cv::Scalar(230, 230, 230));
    Text(image, absl::StrFormat("%g", x), {p.x - 10, p.y + 18});
  }
  for (double y = 0; y <= y1 + 1e-9; y += ys) {
    const cv::Point p = at(x0, y);
    cv::line(image, p, {kLeft + plot_w, p.y}, cv::Scalar(230, 230, 230));
    Text(image, absl::StrFormat("%g", y), {8, p.y + 5});
  }
  Text(image, chart.x_label, {kLeft + plot_w / 2 - 60, kHeight - 12});
  Text(image, chart.y_label, {8, kTop - 8});
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const cv::Scalar colour = kPalette[i % std::size(kPalette)];
    for (size_t j = 1; j < s.points.size(); ++j) {
      const auto& [xa, ya] = s.points[j - 1];
      const auto& [xb, yb] = s.points[j];
      if (chart.steps) {
        cv::line(image, at(xa, ya), at(xb, ya), colour, 2, cv::LINE_AA);
        cv::line(image, at(xb, ya), at(xb, yb), colour, 2, cv::LINE_AA);
      } else {
        cv::line(image, at(xa, ya), at(xb, yb), colour, 2, cv::LINE_AA);
      }
    }
    if (s.points.size() == 1)
      cv::circle(image, at(s.points[0].first, s.points[0].second), 3, colour);
    const int row = kTop + 14 + 18 * static_cast<int>(i);
    if (row > kHeight - 10) continue;  // more series than the legend holds
    cv::line(image, {kWidth - kRight + 15, row - 4}, {kWidth - kRight + 35, row - 4}, colour, 3);
    Text(image, s.name.substr(0, 28), {kWidth - kRight + 40, row}, 0.42);
  }
  return image;
}

double Hours(double seconds) { return seconds / 3600.0; }

}  // namespace

absl::Status WriteCharts(const std::vector<Chart>& charts, const std::string& path) {
  if (charts.empty()) return absl::OkStatus();
  std::vector<cv::Mat> panels;
  for (const Chart& c : charts) panels.push_back(DrawChart(c));
  cv::Mat image;
  cv::vconcat(panels, image);
  try {
    if (cv::imwrite(path, image)) return absl::OkStatus();
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat(path, ": ", e.what()));
  }
  return absl::InternalError(absl::StrCat(path, ": could not be written"));
}

std::vector<Chart> NewsCharts(const json& report) {
  const json& evaluation = report["evaluation_report"];
  if (!evaluation.is_object() || !evaluation.contains("parties")) return {};
  Chart chart{"How the party news spread",
              "hours since the evaluation began",
              "agents who know",
              {},
              /*steps=*/true};
  const double end_s = evaluation.value("elapsed_s", 0.0);
  for (const json& party : evaluation["parties"]) {
    Series s{absl::StrCat(party.value("group", ""), " at ", party.value("place", "")), {}};
    double count = 0;
    const json informed = party.value("informed", json::array());
    for (const json& who : informed) {
      const double x = Hours(who.value("elapsed_s", 0.0));
      ++count;
      if (!s.points.empty() && s.points.back().first == x) {
        s.points.back().second = count;
      } else {
        s.points.push_back({x, count});
      }
    }
    if (end_s > 0) s.points.push_back({Hours(end_s), count});
    chart.series.push_back(std::move(s));
  }
  return {chart};
}

std::vector<Chart> MemoryCharts(const json& report) {
  const json timeline = report.value("memory_timeline", json::array());
  std::vector<Chart> charts;
  for (const auto& [key, title] : std::vector<std::pair<std::string, std::string>>{
           {"episodic_bytes", "Episodic memory per agent"},
           {"semantic_bytes", "Semantic memory per agent"},
           {"spatial_bytes", "Spatial memory per agent"}}) {
    Chart chart{title, "simulated hours", "KB", {}, false};
    std::map<std::string, Series> by_agent;
    for (const json& sample : timeline) {
      const double x = Hours(sample.value("step", 0.0));
      const json agents = sample.value("agents", json::object());
      for (const auto& [name, bytes] : agents.items()) {
        Series& s = by_agent[name];
        s.name = name;
        s.points.push_back({x, bytes.value(key, 0.0) / 1024.0});
      }
    }
    for (auto& [name, s] : by_agent) chart.series.push_back(std::move(s));
    charts.push_back(std::move(chart));
  }
  return charts;
}

}  // namespace ella::community
