// Adoption of a reference handed over by another thread (issue 18): the rule
// Scheduler::admissible (each refusal reason at the first sample that breaks it), O(1) adoption
// that the accessors see at once, and the exchange's hand-shake under two real threads.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drone_fixture.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace tubewalk::test {
namespace {

using core::Refusal;
using runtime::Scheduler;

/// A reference that equals `base` up to sample ks and then climbs by 1 mm per sample (x_ref(z)).
core::Reference splicedReference(const core::Reference& base, int ks, int samples, int node_after = -1) {
  core::Reference r = base;
  r.t.clear();
  r.x.clear();
  r.u.clear();
  r.node.clear();
  for (int k = 0; k < samples; ++k) {
    const auto kb = static_cast<std::size_t>(std::min(k, base.size() - 1));
    r.t.push_back(k * kSampleTime);
    Eigen::VectorXd x = base.x[kb];
    if (k > ks) x[1] += 1e-3 * (k - ks);
    r.x.push_back(x);
    r.u.push_back(base.u[kb]);
    r.node.push_back(k > ks && node_after >= 0 ? node_after : base.node[kb]);
  }
  return r;
}

TEST(Adoption, AdmissibleOnlyAsAContinuationFromTheLoopsSampleOn) {
  const core::DesignArtifact d = lqrArtifact(3);
  std::vector<int> walk(40, 0);
  for (int k = 20; k < 40; ++k) walk[static_cast<std::size_t>(k)] = 1;
  const core::Reference base = hoverReference(40, walk);
  Scheduler s(d, base);
  const core::DesignMap map(d);
  core::ReferenceTrack t;
  t.allocate(6, 2, 80);
  ASSERT_EQ(core::fillTrack(map, d, splicedReference(base, 25, 60), t), "");
  t.splice_sample = 25;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kNone);
  EXPECT_EQ(s.admissible(t, 25), Refusal::kNone) << "splice at the loop's own sample";
  EXPECT_EQ(s.admissible(t, 26), Refusal::kSplicePassed) << "the splice sample has passed";
  // A jump in x_ref at the splice sample itself.
  t.x[25][1] += 1e-6;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kDiscontinuous);
  t.x[25][1] -= 1e-6;
  t.u[3][0] += 1e-3;  // before the loop's sample: not flown any more, not checked
  EXPECT_EQ(s.admissible(t, 10), Refusal::kNone);
  t.u[12][0] += 1e-3;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kDiscontinuous);
  t.u[12][0] -= 1e-3;
  // Walk: 1 -> 0 is not an edge (chain 0 -> 1 -> 2).
  ASSERT_EQ(core::fillTrack(map, d, splicedReference(base, 25, 60, 0), t), "");
  t.splice_sample = 25;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kWalk);
  ASSERT_EQ(core::fillTrack(map, d, splicedReference(base, 25, 60, 2), t), "");
  t.splice_sample = 25;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kNone) << "1 -> 2 is an edge";
  t.t0 = 1.0;
  EXPECT_EQ(s.admissible(t, 10), Refusal::kMismatch);
  t.t0 = 0.0;
  t.splice_sample = 60;  // beyond its own length
  EXPECT_EQ(s.admissible(t, 10), Refusal::kMismatch);
  // A node the design does not have fails to fill at all.
  EXPECT_NE(core::fillTrack(map, d, splicedReference(base, 25, 60, 7), t), "");
  EXPECT_EQ(t.length, 0);
  EXPECT_NE(core::fillTrack(map, d, splicedReference(base, 25, 81), t), "") << "over the capacity";
}

TEST(Adoption, AdoptedTrackIsFlownFromTheNextAccessAndHeldAtItsEnd) {
  const core::DesignArtifact d = lqrArtifact(3);
  const core::Reference base = hoverReference(40);
  Scheduler s(d, base);
  const core::DesignMap map(d);
  core::ReferenceTrack t;
  t.allocate(6, 2, 80);
  ASSERT_EQ(core::fillTrack(map, d, splicedReference(base, 25, 60, 1), t), "");
  t.splice_sample = 25;
  ASSERT_EQ(s.admissible(t, 20), Refusal::kNone);
  EXPECT_EQ(s.length(), 40);
  EXPECT_EQ(s.xRef(50)[1], 0.0);
  s.adopt(&t);
  EXPECT_EQ(s.length(), 60);
  EXPECT_NEAR(s.xRef(30)[1], 5e-3, 1e-15);
  EXPECT_NEAR(s.xRef(100)[1], 34e-3, 1e-15) << "held at its last sample";
  EXPECT_EQ(s.nodeId(30), 1);
  EXPECT_EQ(s.nodeId(20), 0);
  // The Jacobians are the design map's at the new points.
  Eigen::MatrixXd A, B;
  map.map().jacobians(t.x[40], t.u[40], A, B);
  EXPECT_EQ((s.A(40) - A).norm(), 0.0);
}

TEST(Adoption, ScheduledWeightsRefuseAdoption) {
  const core::DesignArtifact d = lqrArtifact(1);
  runtime::WeightSchedule ws;
  ws.phases.push_back({"all", 0.0, Eigen::VectorXd(), Eigen::VectorXd(), 0});
  Scheduler s(d, hoverReference(20), "reference", ws);
  core::ReferenceTrack t;
  t.allocate(6, 2, 20);
  ASSERT_EQ(core::fillTrack(core::DesignMap(d), d, hoverReference(20), t), "");
  t.splice_sample = 10;
  EXPECT_EQ(s.admissible(t, 0), Refusal::kSchedule);
}

// Producer and consumer on two threads: 200 offers, the loop adopts even sequences and refuses odd
// ones; every adopted track it reads is complete (all samples carry its sequence number), the
// answers reach the producer in order, and a refused offer never replaces the flown track.
TEST(Adoption, ExchangeHandsOverWholeTracksBetweenTwoThreads) {
  constexpr int kOffers = 200, kSamples = 50;
  core::ReferenceExchange ex(6, 2, kSamples);
  std::atomic<int> torn{0}, adopted{0}, refused{0}, wrong_answer{0};
  std::thread producer([&] {
    for (int s = 1; s <= kOffers; ++s) {
      core::ReferenceTrack* t = nullptr;
      while ((t = ex.writable()) == nullptr) std::this_thread::yield();
      for (int k = 0; k < kSamples; ++k) t->x[static_cast<std::size_t>(k)].setConstant(s);
      t->length = kSamples;
      t->sequence = static_cast<std::uint64_t>(s);
      ex.offer();
      core::ReferenceExchange::Answer a;
      while ((a = ex.answer()).state == core::ReferenceExchange::State::kOffered) std::this_thread::yield();
      const bool even = s % 2 == 0;
      if (a.sequence != static_cast<std::uint64_t>(s) ||
          a.state != (even ? core::ReferenceExchange::State::kAdopted : core::ReferenceExchange::State::kRefused))
        ++wrong_answer;
    }
    ex.close();
  });
  long k = 0;
  std::uint64_t flying = 0;
  while (!ex.closed()) {
    ++k;
    if (const core::ReferenceTrack* t = ex.pending()) {
      if (t->sequence % 2 == 0) {
        ex.adopt(k);
        flying = t->sequence;
        ++adopted;
      } else {
        ex.refuse(k, Refusal::kSplicePassed);
        ++refused;
      }
    }
    if (const core::ReferenceTrack* a = ex.active()) {
      if (a->sequence != flying) ++torn;
      for (int j = 0; j < kSamples; ++j)
        if (a->x[static_cast<std::size_t>(j)][0] != static_cast<double>(flying)) ++torn;
    }
  }
  producer.join();
  EXPECT_EQ(adopted.load(), kOffers / 2);
  EXPECT_EQ(refused.load(), kOffers / 2);
  EXPECT_EQ(wrong_answer.load(), 0);
  EXPECT_EQ(torn.load(), 0);
}

}  // namespace
}  // namespace tubewalk::test
