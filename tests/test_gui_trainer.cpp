// The background trainer: results published as immutable snapshots, a newer request supersedes
// an older one, Cancel keeps the previous results and says so.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "app/gui/trainer.hpp"
#include "gui_fixture.hpp"

namespace ta {
namespace {

using namespace std::chrono_literals;

AnalysisOptions options(int trees) {
  AnalysisOptions o;
  o.forest.trees = trees;
  o.forest.threads = 1;
  o.folds = 3;
  return o;
}

std::shared_ptr<const Study> study() {
  static auto s = std::make_shared<const Study>(testing::fixtureStudy());
  return s;
}

TEST(GuiTrainer, PublishesASnapshot) {
  std::atomic<int> changes{0};
  app::Trainer trainer(study(), [&] { ++changes; });
  EXPECT_EQ(trainer.latest(), nullptr);
  trainer.request(options(8));
  ASSERT_TRUE(trainer.waitIdle(60s));
  const auto a = trainer.latest();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->options.forest.trees, 8);
  EXPECT_TRUE(a->affectPooled.has_value());
  EXPECT_EQ(trainer.status().generation, 1);
  EXPECT_FALSE(trainer.status().running);
  // The wake-up callback runs just after the result is published.
  for (int i = 0; i < 500 && changes.load() == 0; ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_GE(changes.load(), 1);
}

TEST(GuiTrainer, NewerRequestSupersedes) {
  app::Trainer trainer(study());
  trainer.request(options(2000));
  std::this_thread::sleep_for(20ms);
  trainer.request(options(6));
  ASSERT_TRUE(trainer.waitIdle(60s));
  ASSERT_NE(trainer.latest(), nullptr);
  EXPECT_EQ(trainer.latest()->options.forest.trees, 6);
  EXPECT_EQ(trainer.status().generation, 1);  // the superseded one was never published
}

TEST(GuiTrainer, CancelKeepsPreviousResults) {
  app::Trainer trainer(study());
  trainer.request(options(6));
  ASSERT_TRUE(trainer.waitIdle(60s));
  const auto first = trainer.latest();
  trainer.request(options(5000));
  for (int i = 0; i < 200 && trainer.status().treesDone == 0; ++i)
    std::this_thread::sleep_for(5ms);
  trainer.cancel();
  ASSERT_TRUE(trainer.waitIdle(60s));
  EXPECT_EQ(trainer.latest(), first);
  EXPECT_NE(trainer.status().message.find("cancelled"), std::string::npos);
  EXPECT_FALSE(trainer.status().failed);
}

TEST(GuiTrainer, FailureIsReportedNotThrown) {
  app::Trainer trainer(study());
  AnalysisOptions bad = options(5);
  bad.folds = 1;  // analyzeStudy rejects this with InputError
  trainer.request(bad);
  ASSERT_TRUE(trainer.waitIdle(60s));
  EXPECT_TRUE(trainer.status().failed);
  EXPECT_NE(trainer.status().message.find("fold"), std::string::npos);
  EXPECT_EQ(trainer.latest(), nullptr);
}

TEST(GuiTrainer, DestructorCancelsRunningWork) {
  const auto start = std::chrono::steady_clock::now();
  {
    app::Trainer trainer(study());
    trainer.request(options(100000));
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, 30s);
}

}  // namespace
}  // namespace ta
