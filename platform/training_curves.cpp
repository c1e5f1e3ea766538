#include "platform/training_curves.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace gendp {

namespace {

constexpr const char* kHeader = "step,loss,lr,val_loss,val_action_mm";
constexpr const char* kHeaderV1 = "step,loss,lr,val_loss";  // before val_action_mm

void write_row(std::ostream& o, const CurvePoint& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld,%.9g,%.9g,", static_cast<long long>(p.step), p.loss, p.lr);
  o << buf;
  if (p.val_loss) {
    std::snprintf(buf, sizeof buf, "%.9g", *p.val_loss);
    o << buf;
  }
  o << ',';
  if (p.val_action_mm) {
    std::snprintf(buf, sizeof buf, "%.9g", *p.val_action_mm);
    o << buf;
  }
  o << '\n';
}

}  // namespace

std::vector<CurvePoint> TrainingCurves::read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("curves '" + path + "': cannot open");
  std::string line;
  std::vector<CurvePoint> pts;
  int lineno = 0;
  std::size_t columns = 5;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1) {
      if (line == kHeaderV1) {
        columns = 4;
      } else if (line != kHeader) {
        throw std::runtime_error("curves '" + path + "': line 1: expected header '" + kHeader +
                                 "'");
      }
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != columns) {
      throw std::runtime_error("curves '" + path + "': line " + std::to_string(lineno) +
                               ": expected " + std::to_string(columns) + " fields, got " +
                               std::to_string(f.size()));
    }
    try {
      CurvePoint p;
      p.step = std::stoll(f[0]);
      p.loss = std::stod(f[1]);
      p.lr = std::stod(f[2]);
      if (!f[3].empty()) p.val_loss = std::stod(f[3]);
      if (columns > 4 && !f[4].empty()) p.val_action_mm = std::stod(f[4]);
      pts.push_back(p);
    } catch (const std::exception&) {
      throw std::runtime_error("curves '" + path + "': line " + std::to_string(lineno) +
                               ": not a number");
    }
  }
  return pts;
}

TrainingCurves::TrainingCurves(std::string csv_path, bool resume, std::int64_t resume_step)
    : csv_path_(std::move(csv_path)) {
  if (resume && std::filesystem::exists(csv_path_)) {
    for (const auto& p : read_csv(csv_path_)) {
      if (p.step <= resume_step) points_.push_back(p);
    }
  }
  // Rewrite the kept rows: rows logged after the checkpoint belong to the lost future.
  out_.open(csv_path_, std::ios::trunc);
  if (!out_) throw std::runtime_error("curves '" + csv_path_ + "': cannot write");
  out_ << kHeader << '\n';
  for (const auto& p : points_) write_row(out_, p);
  out_.flush();
}

void TrainingCurves::add(const CurvePoint& p) {
  points_.push_back(p);
  write_row(out_, p);
  out_.flush();
}

void TrainingCurves::plot_png(const std::string& png_path, const std::string& title) const {
  const int W = 900, H = 500, left = 80, right = 20, top = 40, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = INFINITY, hi = -INFINITY;
  std::int64_t s0 = 0, s1 = 1;
  if (!points_.empty()) {
    s0 = points_.front().step;
    s1 = std::max(points_.back().step, s0 + 1);
  }
  for (const auto& p : points_) {
    for (double v : {p.loss, p.val_loss.value_or(NAN)}) {
      if (std::isfinite(v) && v > 0) {
        lo = std::min(lo, std::log10(v));
        hi = std::max(hi, std::log10(v));
      }
    }
  }
  if (!std::isfinite(lo)) lo = -1, hi = 0;
  if (hi - lo < 0.5) lo -= 0.25, hi += 0.25;
  auto px = [&](std::int64_t s) {
    return left + static_cast<int>((W - left - right) * double(s - s0) / double(s1 - s0));
  };
  auto py = [&](double v) {
    return top + static_cast<int>((H - top - bottom) * (hi - std::log10(v)) / (hi - lo));
  };
  cv::rectangle(img, {left, top}, {W - right, H - bottom}, cv::Scalar(0, 0, 0), 1);
  for (int d = static_cast<int>(std::ceil(lo)); d <= static_cast<int>(std::floor(hi)); ++d) {
    const int y = py(std::pow(10.0, d));
    cv::line(img, {left, y}, {W - right, y}, cv::Scalar(220, 220, 220), 1);
    cv::putText(img, "1e" + std::to_string(d), {8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1);
  }
  cv::putText(img, std::to_string(s0), {left, H - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1);
  cv::putText(img, std::to_string(s1) + " steps", {W - right - 110, H - bottom + 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, title + "   blue: train loss   red: validation loss", {left, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  cv::Point prev(-1, -1), prev_val(-1, -1);
  for (const auto& p : points_) {
    if (std::isfinite(p.loss) && p.loss > 0) {
      cv::Point q(px(p.step), py(p.loss));
      if (prev.x >= 0) cv::line(img, prev, q, cv::Scalar(200, 80, 0), 1, cv::LINE_AA);
      prev = q;
    }
    if (p.val_loss && std::isfinite(*p.val_loss) && *p.val_loss > 0) {
      cv::Point q(px(p.step), py(*p.val_loss));
      if (prev_val.x >= 0) cv::line(img, prev_val, q, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
      cv::circle(img, q, 3, cv::Scalar(0, 0, 220), cv::FILLED);
      prev_val = q;
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(png_path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw std::runtime_error("curves plot '" + png_path + "': cannot write");
}

}  // namespace gendp
