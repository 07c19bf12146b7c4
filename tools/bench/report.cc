#include "report.h"

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ella::tools::bench {
namespace {

absl::Status Written(const std::ofstream& out, const std::string& path) {
  return out ? absl::OkStatus() : absl::InternalError(absl::StrCat("cannot write ", path));
}

}  // namespace

absl::Status WriteCsv(const std::vector<BenchRow>& rows, const std::string& path) {
  std::ofstream out(path);
  out << "n,method,queries,p50_ms,p95_ms,p99_ms,qps_1_thread,qps_2_threads,recall_at_k,"
         "identical_share,compared_queries,ingest_events_per_s,rss_bytes_per_event,"
         "disk_bytes_per_event,startup_ms,bytes_per_query,read_gb_per_s,bandwidth_share,"
         "index_build_s\n";
  for (const BenchRow& r : rows) {
    out << absl::StrFormat(
        "%d,%s,%d,%.4f,%.4f,%.4f,%.1f,%.1f,%.4f,%.4f,%d,%.0f,%.1f,%.1f,%.1f,%d,%.2f,%.3f,%.2f\n",
        r.n, r.method, r.queries, r.p50_ms, r.p95_ms, r.p99_ms, r.qps_1_thread, r.qps_2_threads,
        r.recall_at_k, r.identical_share, r.compared_queries, r.ingest_events_per_s,
        r.rss_bytes_per_event, r.disk_bytes_per_event, r.startup_ms, r.bytes_per_query,
        r.read_gb_per_s, r.bandwidth_share, r.index_build_s);
  }
  return Written(out, path);
}

absl::Status WriteMarkdown(const std::vector<BenchRow>& rows, const std::string& header,
                           const std::string& path) {
  std::ofstream out(path);
  out << header << "\n\n"
      << "| N | method | p50 ms | p95 ms | p99 ms | QPS 1 thr | QPS 2 thr | recall@k | "
         "identical | MB/query | GB/s | of bandwidth | ingest ev/s | RSS B/ev | disk B/ev | "
         "start-up ms | index build s |\n"
      << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
         "\n";
  for (const BenchRow& r : rows) {
    // Bandwidth figures only for the full scans; "-" elsewhere.
    const std::string scan =
        r.bytes_per_query == 0
            ? "- | - | -"
            : absl::StrFormat("%.2f | %.1f | %.0f%%", static_cast<double>(r.bytes_per_query) / 1e6,
                              r.read_gb_per_s, 100 * r.bandwidth_share);
    out << absl::StrFormat(
        "| %d | %s | %.3f | %.3f | %.3f | %.0f | %.0f | %.3f | %.0f/%d | %s | %.0f | %.0f | "
        "%.0f | %.1f | %s |\n",
        r.n, r.method, r.p50_ms, r.p95_ms, r.p99_ms, r.qps_1_thread, r.qps_2_threads, r.recall_at_k,
        r.identical_share * static_cast<double>(r.compared_queries), r.compared_queries, scan,
        r.ingest_events_per_s, r.rss_bytes_per_event, r.disk_bytes_per_event, r.startup_ms,
        r.index_build_s > 0 ? absl::StrFormat("%.1f", r.index_build_s) : "-");
  }
  return Written(out, path);
}

absl::Status WritePlot(const std::vector<BenchRow>& rows, const std::string& path) {
  // The plot area is kWidth wide; the legend gets a column of its own to the right, so it
  // never covers a line.
  constexpr int kWidth = 900, kHeight = 600, kMargin = 80, kLegendWidth = 380;
  std::map<std::string, std::vector<std::pair<double, double>>> series;
  double min_n = INFINITY, max_n = 0, min_ms = INFINITY, max_ms = 0;
  for (const BenchRow& r : rows) {
    const double ms = std::max(r.p50_ms, 1e-3);
    series[r.method].emplace_back(static_cast<double>(r.n), ms);
    min_n = std::min(min_n, static_cast<double>(r.n));
    max_n = std::max(max_n, static_cast<double>(r.n));
    min_ms = std::min(min_ms, ms);
    max_ms = std::max(max_ms, ms);
  }
  if (series.empty()) return absl::InvalidArgumentError("nothing to plot");
  // Whole decades on both axes.
  const double x0 = std::floor(std::log10(min_n)),
               x1 = std::max(x0 + 1, std::ceil(std::log10(max_n)));
  const double y0 = std::floor(std::log10(min_ms)),
               y1 = std::max(y0 + 1, std::ceil(std::log10(max_ms)));
  const auto to_pixel = [&](double n, double ms) {
    const double fx = (std::log10(n) - x0) / (x1 - x0);
    const double fy = (std::log10(ms) - y0) / (y1 - y0);
    return cv::Point(kMargin + static_cast<int>(fx * (kWidth - 2 * kMargin)),
                     kHeight - kMargin - static_cast<int>(fy * (kHeight - 2 * kMargin)));
  };
  cv::Mat image(kHeight, kWidth + kLegendWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar grid(220, 220, 220), ink(40, 40, 40);
  for (double d = x0; d <= x1; d += 1) {
    cv::line(image, to_pixel(std::pow(10, d), std::pow(10, y0)),
             to_pixel(std::pow(10, d), std::pow(10, y1)), grid);
    cv::putText(image, absl::StrFormat("1e%d", static_cast<int>(d)),
                to_pixel(std::pow(10, d), std::pow(10, y0)) + cv::Point(-15, 25),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, ink);
  }
  for (double d = y0; d <= y1; d += 1) {
    cv::line(image, to_pixel(std::pow(10, x0), std::pow(10, d)),
             to_pixel(std::pow(10, x1), std::pow(10, d)), grid);
    cv::putText(image, absl::StrFormat("%g ms", std::pow(10, d)),
                to_pixel(std::pow(10, x0), std::pow(10, d)) + cv::Point(-75, 5),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, ink);
  }
  cv::putText(image, "events in memory (N)", cv::Point(kWidth / 2 - 90, kHeight - 20),
              cv::FONT_HERSHEY_SIMPLEX, 0.6, ink);
  cv::putText(image, "ella-bench: p50 retrieval latency", cv::Point(kMargin, 40),
              cv::FONT_HERSHEY_SIMPLEX, 0.7, ink, 2);
  // Tableau's ten categorical colours (BGR), one per method; past ten, a marker shape tells
  // methods of the same colour apart.
  const cv::Scalar palette[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                                {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                                {34, 189, 188},  {207, 190, 23}};
  int index = 0;
  for (const auto& [method, points] : series) {
    const cv::Scalar colour = palette[index % std::size(palette)];
    const bool square = (index / std::size(palette)) % 2 == 1;
    const auto marker = [&](cv::Point p) {
      if (square) {
        cv::rectangle(image, p - cv::Point(4, 4), p + cv::Point(4, 4), colour, cv::FILLED);
      } else {
        cv::circle(image, p, 4, colour, cv::FILLED, cv::LINE_AA);
      }
    };
    for (size_t i = 0; i < points.size(); ++i) {
      const cv::Point p = to_pixel(points[i].first, points[i].second);
      marker(p);
      if (i > 0)
        cv::line(image, to_pixel(points[i - 1].first, points[i - 1].second), p, colour, 2,
                 cv::LINE_AA);
    }
    const cv::Point legend(kWidth, kMargin + 10 + 24 * index);
    cv::line(image, legend, legend + cv::Point(30, 0), colour, 3);
    marker(legend + cv::Point(15, 0));
    cv::putText(image, method, legend + cv::Point(40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink);
    ++index;
  }
  try {
    if (!cv::imwrite(path, image)) return absl::InternalError(absl::StrCat("cannot write ", path));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

}  // namespace ella::tools::bench
