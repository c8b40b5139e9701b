// core::Budget: the deadline, the active scope seen from other threads, progress forwarding and
// the BudgetExceeded reason.
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "tubewalk/core/budget.hpp"

namespace tubewalk::core {
namespace {

TEST(Budget, WithoutActiveBudgetEverythingIsANoOp) {
  ASSERT_EQ(activeBudget(), nullptr);
  EXPECT_NO_THROW(checkBudget("nothing"));
  EXPECT_FALSE(budgetExpired());
  EXPECT_NO_THROW(reportProgress("nobody listens"));
}

TEST(Budget, UnlimitedNeverExpires) {
  const Budget b(0.0);
  EXPECT_FALSE(b.limited());
  EXPECT_FALSE(b.expired());
  EXPECT_NO_THROW(b.check("x"));
}

TEST(Budget, ExpiredBudgetThrowsWithItsLimitAndPlace) {
  const Budget b(1e-9);  // expires at once
  std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(b.limited());
  EXPECT_TRUE(b.expired());
  try {
    b.check("the RPI");
    FAIL() << "no BudgetExceeded";
  } catch (const BudgetExceeded& e) {
    EXPECT_EQ(e.where(), "the RPI");
    EXPECT_GE(e.elapsed(), e.limit());
    EXPECT_NE(std::string(e.what()).find("in the RPI"), std::string::npos) << e.what();
  }
}

TEST(Budget, ScopeIsSeenByOtherThreadsAndNests) {
  std::vector<std::string> lines;
  const Budget outer(0.0, [&lines](const std::string& s) { lines.push_back("outer: " + s); });
  {
    const Budget::Scope so(outer);
    std::thread([] { reportProgress("from a worker"); }).join();
    EXPECT_EQ(outer.lastProgress(), "from a worker");
    const Budget inner(1e-9);
    {
      const Budget::Scope si(inner);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      EXPECT_TRUE(budgetExpired());
      bool thrown = false;
      std::thread([&thrown] {
        try {
          checkBudget("an LP");
        } catch (const BudgetExceeded&) {
          thrown = true;
        }
      }).join();
      EXPECT_TRUE(thrown);
    }
    EXPECT_EQ(activeBudget(), &outer);
    EXPECT_FALSE(budgetExpired());
  }
  EXPECT_EQ(activeBudget(), nullptr);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "outer: from a worker");
}

TEST(Budget, ShortNumber) {
  EXPECT_EQ(shortNumber(0.000123456), "0.000123");
  EXPECT_EQ(shortNumber(12345.0), "1.23e+04");
}

}  // namespace
}  // namespace tubewalk::core
