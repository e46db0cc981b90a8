// The arbitration rule over scripted arrivals (issue 24): each test scripts what the plant's
// command reader would hand over, period by period, and checks what a user relies on.

#include "riderless/plant/command_arbiter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "alloc_counter.h"
#include "command_arbiter_fixture.h"

namespace riderless::plant {
namespace {

using namespace arbiter_testing;
using bus::Command;
using bus::WriterId;

TEST_F(CommandArbiterTest, TheFirstAnswerTakesChargeAndALaterControllerJoinsAsAStandby) {
  EXPECT_EQ(Period({}).outcome, Outcome::kMissing);
  EXPECT_FALSE(arbiter.has_commander());
  const Decision first = Period({&primary});
  EXPECT_EQ(first.outcome, Outcome::kFirstCharge);
  EXPECT_EQ(arbiter.commander(), primary.id);
  EXPECT_EQ(arbiter.commander_source_id(), 11u);
  EXPECT_EQ(Run(5, {&primary}, primary), 5);
  // The standby starts later: it answers every state, and the primary's answers are applied.
  EXPECT_EQ(Run(100, {&standby, &primary}, primary), 100);
  EXPECT_EQ(Report(standby).standing, Standing::kVetted);
  EXPECT_EQ(Report(standby).agreements, 100u);
  EXPECT_EQ(arbiter.counts().changes + arbiter.counts().foreign + arbiter.counts().reported, 0u);
}

TEST_F(CommandArbiterTest, OfTwoFirstAnswersToOneStateTheStrongerTakesCharge) {
  // Whichever the middleware hands over first: --standby and --strength rank them.
  EXPECT_EQ(Period({&standby, &primary}).writer, primary.id);
  CommandArbiter other;
  other.BeginPeriod(1, TimeOf(1));
  other.Offer(primary.id, primary.Answer(1));
  other.Offer(standby.id, standby.Answer(1));
  EXPECT_EQ(other.Decide().writer, primary.id);
}

TEST_F(CommandArbiterTest, AKillOfTheCommanderCostsNoPeriod) {
  Running();
  // kill -9: the primary answers no more. In that very period the standby's answer to the
  // same state is applied.
  Begin();
  arbiter.Offer(standby.id, standby.Answer(seq), 1234);
  const Decision d = arbiter.Decide();
  EXPECT_EQ(d.taken_ns, 1234);  // for the latency the plant reports
  EXPECT_EQ(d.outcome, Outcome::kFailover);
  EXPECT_EQ(d.writer, standby.id);
  EXPECT_EQ(d.previous, primary.id);
  EXPECT_EQ(d.command.state_sequence_number, seq);
  EXPECT_EQ(arbiter.commander(), standby.id);
  EXPECT_EQ(Run(50, {&standby}, standby), 50);
  EXPECT_EQ(arbiter.counts().missing + arbiter.counts().foreign, 0u);
  EXPECT_EQ(arbiter.counts().changes, 1u);
}

TEST_F(CommandArbiterTest, TwentyKillsAndRestartsWithThePlainCommandLineMissNoPeriod) {
  // The soak's pattern: kill the one in charge, restart it 2 s later as it was (a new writer,
  // the same source_id and strength), kill the next one in charge 30 s after the last kill.
  Running();
  std::vector<Controller> up = {primary, standby};
  std::uint16_t next_writer = 10;
  for (int kill = 0; kill < 20; ++kill) {
    const auto victim = std::find_if(up.begin(), up.end(),
                                     [&](const Controller& c) { return c.id == arbiter.commander(); });
    ASSERT_NE(victim, up.end()) << kill;
    Controller restarted = *victim;
    up.erase(victim);
    restarted.id = Writer(next_writer++);
    const Controller survivor = up[0];
    EXPECT_EQ(Run(200, {&survivor}, survivor), 200) << "kill " << kill;
    up.push_back(restarted);
    EXPECT_EQ(Run(100, {&up[0], &up[1]}, survivor), 100) << "kill " << kill;
    EXPECT_EQ(Report(restarted).standing, Standing::kVetted) << kill;
  }
  EXPECT_EQ(arbiter.counts().changes, 20u);
  EXPECT_EQ(arbiter.counts().missing + arbiter.counts().late, 0u);
  EXPECT_EQ(arbiter.counts().foreign + arbiter.counts().refused, 0u);
}

TEST_F(CommandArbiterTest, AFrozenPrimaryThawsAsAStandbyWithoutAFight) {
  Running();
  EXPECT_EQ(Run(20, {&standby}, standby), 20);  // SIGSTOP: the standby from the first period
  // SIGCONT: the primary first sends what it had queued (answers to old states), then answers
  // every state again, sooner than the standby. The standby keeps charge.
  Begin();
  for (std::uint64_t old = seq - 3; old < seq; ++old) arbiter.Offer(primary.id, primary.Answer(old));
  Send(primary);
  Send(standby);
  EXPECT_EQ(arbiter.Decide().writer, standby.id);
  EXPECT_EQ(Run(500, {&primary, &standby}, standby), 500);
  EXPECT_EQ(arbiter.counts().changes, 1u);
  EXPECT_EQ(Report(primary).standing, Standing::kVetted);
  EXPECT_EQ(arbiter.counts().foreign, 0u);
  EXPECT_GE(arbiter.counts().older_state, 3u);
}

TEST_F(CommandArbiterTest, AStrongerPrimaryFoundLateJoinsAsAStandbyNeverForeign) {
  EXPECT_EQ(Run(100, {&standby}, standby), 100);  // the standby was found first
  EXPECT_EQ(Run(300, {&primary, &standby}, standby), 300);
  EXPECT_EQ(Report(primary).standing, Standing::kVetted);
  EXPECT_EQ(arbiter.counts().foreign + arbiter.counts().reported, 0u);
  // Charge moves when the one in charge misses, not before; then it stays.
  EXPECT_EQ(Period({&primary}).outcome, Outcome::kFailover);
  EXPECT_EQ(Run(100, {&standby, &primary}, primary), 100);
  EXPECT_EQ(arbiter.counts().changes, 1u);
}

TEST_F(CommandArbiterTest, ARestartWithANewWriterAndTheSameSourceIdIsAStandby) {
  Running();
  EXPECT_EQ(Run(10, {&standby}, standby), 10);  // the primary died
  Controller restarted = primary;
  restarted.id = Writer(3);
  EXPECT_EQ(Run(200, {&restarted, &standby}, standby), 200);
  EXPECT_EQ(Report(restarted).standing, Standing::kVetted);
  // The old writer, silent for longer than forget_after_periods, no longer counts as
  // sharing the source_id.
  EXPECT_FALSE(Report(restarted).shares_source_id);
  EXPECT_EQ(Period({&restarted}).writer, restarted.id);  // and the standby dies
  EXPECT_EQ(arbiter.counts().missing, 0u);
}

TEST_F(CommandArbiterTest, AFloodAtTenKilohertzFromOneWriterPushesNoOneOut) {
  Running();
  // 100 commands a period (10 kHz) from one writer claiming strength 1000 and the primary's
  // source_id: answers to this state that keep changing, to old states, to states never
  // published, failsafe requests. The primary's answer comes in the middle of them.
  const Controller flooder{Writer(9), 11, 1000, 1, 1.5};
  const auto flood = [&](int from, int to) {
    for (int i = from; i < to; ++i) {
      Command c = flooder.Answer(i % 4 == 1 ? seq - 1 - i % 5 : seq + (i % 4 == 2 ? 7 : 0));
      c.torque = 1.5 - 1e-3 * i;
      c.failsafe = i % 4 == 3;
      arbiter.Offer(flooder.id, c);
    }
  };
  const std::int64_t allocations = testing::AllocationCount();
  int primary_applied = 0;
  for (int k = 0; k < 300; ++k) {
    Begin();
    flood(0, 50);
    Send(primary);
    flood(50, 100);
    Send(standby);
    const Decision& d = arbiter.Decide();
    primary_applied += d.writer == primary.id && d.command == primary.Answer(seq);
  }
  EXPECT_EQ(testing::AllocationCount(), allocations) << "Offer and Decide allocated";
  EXPECT_EQ(primary_applied, 300);
  EXPECT_EQ(Report(standby).standing, Standing::kVetted);
  EXPECT_EQ(Report(standby).agreements, 330u);  // compared every period despite the flood
  // The flood is counted, and reported once its answers to old states disagree.
  EXPECT_EQ(Report(flooder).commands, 300u * 100);
  EXPECT_EQ(Report(flooder).standing, Standing::kDisagreeing);
  // And the standby still takes over in the period the primary dies.
  Begin();
  flood(0, 100);
  Send(standby);
  EXPECT_EQ(arbiter.Decide().writer, standby.id);
  EXPECT_EQ(arbiter.counts().refused, 0u);
}

TEST_F(CommandArbiterTest, ReorderedAndDuplicatedCommandsDecideAsInOrder) {
  // The same arrivals, once in order and once shuffled with every command doubled, give the
  // same decisions; the copies are counted, not applied twice.
  const Controller impostor{Writer(7), 77, 1000, 1, 0.4};
  CommandArbiter in_order, shuffled;
  std::mt19937 rng(24);
  for (std::uint64_t s = 1; s <= 400; ++s) {
    std::vector<std::pair<WriterId, Command>> arrivals;
    if (s % 97 != 0) arrivals.emplace_back(primary.id, primary.Answer(s));  // it misses some
    arrivals.emplace_back(standby.id, standby.Answer(s));
    if (s > 50) arrivals.emplace_back(impostor.id, impostor.Answer(s));
    if (s > 2) arrivals.emplace_back(primary.id, primary.Answer(s - 2));  // old ones
    in_order.BeginPeriod(s, TimeOf(s));
    for (const auto& [w, c] : arrivals) in_order.Offer(w, c);
    std::vector<std::pair<WriterId, Command>> twice = arrivals;
    twice.insert(twice.end(), arrivals.begin(), arrivals.end());
    std::shuffle(twice.begin(), twice.end(), rng);
    shuffled.BeginPeriod(s, TimeOf(s));
    for (const auto& [w, c] : twice) shuffled.Offer(w, c);
    const Decision a = in_order.Decide(), b = shuffled.Decide();
    ASSERT_EQ(a.outcome, b.outcome) << s;
    ASSERT_EQ(a.writer, b.writer) << s;
    ASSERT_EQ(a.command, b.command) << s;
  }
  EXPECT_EQ(shuffled.counts().offered, 2 * in_order.counts().offered);
  EXPECT_GT(shuffled.counts().duplicates, 700u);
  EXPECT_EQ(shuffled.counts().conflicts, 0u);
  EXPECT_EQ(shuffled.counts().changes, in_order.counts().changes);
}

TEST_F(CommandArbiterTest, TheCommandersAnswerDecidesAtOnceAndASlowerStandbyIsStillJudged) {
  // The plant may decide as soon as the commander's answer is in (less latency on hardware):
  // the standby's answer comes after the decision, and still counts toward its vetting.
  ASSERT_EQ(Run(1, {&primary}, primary), 1);
  for (int k = 0; k < 20; ++k) {
    Begin();
    EXPECT_FALSE(arbiter.commander_answered());
    Send(primary);
    ASSERT_TRUE(arbiter.commander_answered());
    EXPECT_EQ(arbiter.Decide().writer, primary.id);
    Send(standby);
  }
  EXPECT_EQ(Report(standby).standing, Standing::kVetted);
  EXPECT_EQ(arbiter.counts().after_deadline, 20u);
  EXPECT_EQ(Period({&standby}).outcome, Outcome::kFailover);
}

TEST_F(CommandArbiterTest, ACommandForAnOldStateNeverAnswersThisOne) {
  ASSERT_EQ(Run(20, {&primary}, primary), 20);
  // The primary's answer to the previous state comes in this period, and none to this one:
  // applied as late (it is newer than what was applied), charge unchanged.
  Begin();
  Begin();
  arbiter.Offer(primary.id, primary.Answer(seq - 1));
  Decision d = arbiter.Decide();
  EXPECT_EQ(d.outcome, Outcome::kLate);
  EXPECT_EQ(d.command.state_sequence_number, seq - 1);
  EXPECT_EQ(arbiter.commander(), primary.id);
  // Not twice, and not for a state older than late_max_age_periods.
  const Command applied_late = d.command;
  Begin();
  arbiter.Offer(primary.id, applied_late);
  arbiter.Offer(primary.id, primary.Answer(seq - 4));
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
  // Answers to states this plant never published: the next one, or this number from an
  // earlier run (another sample time).
  Begin();
  arbiter.Offer(primary.id, primary.Answer(seq + 1));
  Command earlier_run = primary.Answer(seq);
  earlier_run.state_sample_time_ns -= 1;
  arbiter.Offer(primary.id, earlier_run);
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
  EXPECT_EQ(arbiter.counts().unknown_state, 2u);
  EXPECT_EQ(arbiter.misses(), 4);  // the primary's periods without an answer in time
  // A standby's answer in time beats the commander's late one (after a period that no one
  // answered in time).
  EXPECT_EQ(Run(20, {&primary, &standby}, primary), 20);
  Begin();
  Begin();
  arbiter.Offer(primary.id, primary.Answer(seq - 1));
  Send(standby);
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kFailover);
}

TEST_F(CommandArbiterTest, TheHandshakesRepeatedStateZeroIsANewStateEachTime) {
  // The plant publishes state 0 once a period until a controller answers (a new sample time
  // each time): an answer to an earlier repeat answers an earlier state.
  arbiter.BeginPeriod(0, TimeOf(0));
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
  arbiter.BeginPeriod(0, TimeOf(1));
  Command c = primary.Answer(0);
  arbiter.Offer(primary.id, c);  // to the first repeat
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
  arbiter.BeginPeriod(0, TimeOf(2));
  c.state_sample_time_ns = TimeOf(2);
  arbiter.Offer(primary.id, c);
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kFirstCharge);
}

}  // namespace
}  // namespace riderless::plant
