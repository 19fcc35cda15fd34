// A DAgger run folder's summaries read back on resume: what was written comes back, and a
// hand-edited number that no field's type holds is an error naming the file (nlohmann's
// get<int>() of 1e22 was undefined behaviour; 3.7 was read as 3).
#include "drive/dagger/run_folder.h"

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

std::string error_reading(const std::string& file) {
  try {
    read_train_summary(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string train_json(const std::string& best_epoch, const std::string& train_samples) {
  return R"({"train_samples": )" + train_samples +
         R"(, "validation_samples": 10, "episodes": 2, "best_epoch": )" + best_epoch +
         R"(, "val_loss": 0.5, "val_within_one_bin": 0.9, "val_mean_abs_error_per_m": 0.01,
             "param_change": 0, "seconds": 1.5})";
}

TEST(RunFolder, ATrainingSummaryReadsBackWhatWasWritten) {
  ScratchDir dir("run-folder");
  TrainSummary s;
  s.train_samples = 123;
  s.validation_samples = 45;
  s.episodes = 6;
  s.best_epoch = 7;
  s.val_loss = 0.25;
  write_train_summary(dir.file("train.json"), s);
  const TrainSummary back = read_train_summary(dir.file("train.json"));
  EXPECT_EQ(back.train_samples, 123u);
  EXPECT_EQ(back.best_epoch, 7);
  EXPECT_EQ(back.val_loss, 0.25);
}

TEST(RunFolder, WholeNumbersTheirFieldCannotHoldAreErrorsNamingTheFile) {
  ScratchDir dir("run-folder");
  const std::string f = dir.file("train.json");
  testing::write_text(f, train_json("1e22", "100"));
  EXPECT_NE(error_reading(f).find(f + ": not a training summary: 'best_epoch': 1e+22 is not a "
                                      "whole number in [-2147483648, 2147483647]"),
            std::string::npos)
      << error_reading(f);
  testing::write_text(f, train_json("3.7", "100"));
  EXPECT_NE(error_reading(f).find("'best_epoch': 3.7 is not"), std::string::npos);
  testing::write_text(f, train_json("3", "-5"));
  EXPECT_NE(error_reading(f).find("'train_samples': -5 is not a whole number in [0, "),
            std::string::npos)
      << error_reading(f);
  testing::write_text(f, train_json("3", "100"));
  EXPECT_EQ(error_reading(f), "");
}

}  // namespace
}  // namespace alvinn::drive
