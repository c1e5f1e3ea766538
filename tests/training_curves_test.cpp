#include "platform/training_curves.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace gendp {
namespace {

std::filesystem::path temp_dir(const char* name) {
  auto d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(TrainingCurves, WritesReadsAndPlots) {
  const auto dir = temp_dir("gendp_curves_test");
  const std::string csv = (dir / "curves.csv").string();
  {
    TrainingCurves c(csv, false);
    for (int s = 1; s <= 30; ++s) {
      CurvePoint p{s, 1.0 / s, 1e-4, std::nullopt};
      if (s % 10 == 0) p.val_loss = 2.0 / s;
      if (s % 10 == 0) p.val_action_mm = 100.0 / s;
      c.add(p);
    }
    c.plot_png((dir / "curves.png").string(), "test");
  }
  const auto pts = TrainingCurves::read_csv(csv);
  ASSERT_EQ(pts.size(), 30u);
  EXPECT_EQ(pts[9].step, 10);
  ASSERT_TRUE(pts[9].val_loss.has_value());
  EXPECT_DOUBLE_EQ(*pts[9].val_loss, 0.2);
  EXPECT_FALSE(pts[8].val_loss.has_value());
  ASSERT_TRUE(pts[19].val_action_mm.has_value());
  EXPECT_DOUBLE_EQ(*pts[19].val_action_mm, 5.0);
  EXPECT_FALSE(pts[18].val_action_mm.has_value());
  EXPECT_GT(std::filesystem::file_size(dir / "curves.png"), 1000u);
}

TEST(TrainingCurves, ResumeDropsRowsAfterTheCheckpoint) {
  const auto dir = temp_dir("gendp_curves_resume");
  const std::string csv = (dir / "curves.csv").string();
  {
    TrainingCurves c(csv, false);
    for (int s = 1; s <= 10; ++s) c.add({s, 1.0, 1e-4, std::nullopt});
  }
  {
    TrainingCurves c(csv, /*resume=*/true, /*resume_step=*/6);
    EXPECT_EQ(c.points().size(), 6u);
    c.add({7, 0.5, 1e-4, std::nullopt});
  }
  const auto pts = TrainingCurves::read_csv(csv);
  ASSERT_EQ(pts.size(), 7u);
  EXPECT_DOUBLE_EQ(pts.back().loss, 0.5);
}

// Runs trained before the val_action_mm column resume: the 4-column file reads, and is
// rewritten with 5 columns.
TEST(TrainingCurves, ResumesAFileWithoutTheActionErrorColumn) {
  const auto dir = temp_dir("gendp_curves_v1");
  const std::string csv = (dir / "curves.csv").string();
  {
    std::ofstream o(csv);
    o << "step,loss,lr,val_loss\n10,0.5,1e-4,\n20,0.25,1e-4,0.3\n30,0.2,1e-4,\n";
  }
  {
    TrainingCurves c(csv, /*resume=*/true, /*resume_step=*/20);
    ASSERT_EQ(c.points().size(), 2u);
    EXPECT_DOUBLE_EQ(*c.points()[1].val_loss, 0.3);
    CurvePoint p{30, 0.1, 1e-4, 0.2};
    p.val_action_mm = 12.5;
    c.add(p);
  }
  const auto pts = TrainingCurves::read_csv(csv);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_FALSE(pts[1].val_action_mm.has_value());
  EXPECT_DOUBLE_EQ(*pts[2].val_action_mm, 12.5);
}

TEST(TrainingCurves, MalformedCsvNamesFileAndLine) {
  const auto dir = temp_dir("gendp_curves_bad");
  const std::string csv = (dir / "bad.csv").string();
  {
    std::ofstream o(csv);
    o << "step,loss,lr,val_loss\n1,0.5,1e-4,\n2,zz,1e-4,\n";
  }
  try {
    TrainingCurves::read_csv(csv);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos);
  }
  EXPECT_THROW(TrainingCurves::read_csv((dir / "missing.csv").string()), std::runtime_error);
}

TEST(TrainingCurves, UnwritablePlotIsAnError) {
  TrainingCurves c((temp_dir("gendp_curves_np") / "c.csv").string(), false);
  c.add({1, 1.0, 1e-4, std::nullopt});
  EXPECT_THROW(c.plot_png("/nonexistent-dir/x.png", "t"), std::runtime_error);
}

}  // namespace
}  // namespace gendp
