#pragma once
// Loss curves of a training run: one CSV row per logged step, flushed as written (a crash
// loses at most the row being written), and a PNG plot redrawn from the rows on demand.
// Columns: step, loss, lr, val_loss and val_action_mm (empty when no validation ran at that
// step; files written before val_action_mm existed have 4 columns and still read).
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace gendp {

struct CurvePoint {
  std::int64_t step = 0;
  double loss = 0;
  double lr = 0;
  std::optional<double> val_loss;
  std::optional<double> val_action_mm;  // open-loop position error of sampled chunks, mm
};

class TrainingCurves {
 public:
  // Opens (appends to) csv_path; with resume=false an existing file is replaced. When
  // resuming, rows after `resume_step` (written after the checkpoint) are dropped.
  TrainingCurves(std::string csv_path, bool resume, std::int64_t resume_step = 0);

  void add(const CurvePoint& p);
  const std::vector<CurvePoint>& points() const { return points_; }
  // Log-scale loss and validation loss vs step; throws std::runtime_error naming the file if
  // it cannot be written.
  void plot_png(const std::string& png_path, const std::string& title) const;

  // Parses a curves CSV (throws naming the file and line on malformed rows).
  static std::vector<CurvePoint> read_csv(const std::string& path);

 private:
  std::string csv_path_;
  std::ofstream out_;
  std::vector<CurvePoint> points_;
};

}  // namespace gendp
