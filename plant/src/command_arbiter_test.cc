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

namespace riderless::plant {
namespace {

using bus::Command;
using bus::WriterId;

constexpr std::int64_t kPeriodNs = 10'000'000;
std::int64_t TimeOf(std::uint64_t seq) {
  return 1'000'000'000 + static_cast<std::int64_t>(seq) * kPeriodNs;
}
// What every honest controller computes for state `seq` (a stand-in for K(v)·x).
double Law(std::uint64_t seq) { return 0.5 * std::sin(0.07 * static_cast<double>(seq)); }

WriterId Writer(std::uint16_t n) {
  WriterId w;
  w.guid[0] = 0x01;
  w.guid[10] = static_cast<std::uint8_t>(n >> 8);
  w.guid[11] = static_cast<std::uint8_t>(n);
  w.guid[15] = 0x02;
  return w;
}

struct Controller {
  WriterId id;
  std::uint32_t source_id;
  std::int32_t strength;
  double gain = 1;  // times the law: another schedule, or a swap under way
  double bias = 0;  // added: an impostor
  std::string schedule = "paper";
  Command Answer(std::uint64_t seq) const {
    return {.bicycle_id = 1, .source_id = source_id, .state_sequence_number = seq,
            .state_sample_time_ns = TimeOf(seq), .torque = gain * Law(seq) + bias,
            .schedule_id = std::string_view(schedule), .ownership_strength = strength};
  }
};

class CommandArbiterTest : public ::testing::Test {
 protected:
  CommandArbiter arbiter;
  std::uint64_t seq = 0;  // the period's state
  Controller primary{Writer(1), 11, 100}, standby{Writer(2), 22, 50};

  void Begin() {
    ++seq;
    arbiter.BeginPeriod(seq, TimeOf(seq));
  }
  void Send(const Controller& c) { arbiter.Offer(c.id, c.Answer(seq)); }
  Decision Period(std::initializer_list<const Controller*> answering) {
    Begin();
    for (const Controller* c : answering) Send(*c);
    return arbiter.Decide();
  }
  // Runs `n` periods; returns in how many `applied`'s answer to that period's state was.
  int Run(int n, std::initializer_list<const Controller*> answering, const Controller& applied) {
    int ok = 0;
    for (int k = 0; k < n; ++k) {
      const Decision d = Period(answering);
      ok += d.fresh() && d.writer == applied.id && d.command == applied.Answer(seq);
    }
    return ok;
  }
  // Both controllers up, the primary in charge, the standby vetted.
  void Running() {
    ASSERT_EQ(Run(1, {&primary}, primary), 1);
    ASSERT_EQ(Run(30, {&primary, &standby}, primary), 30);
    ASSERT_EQ(Report(standby).standing, Standing::kVetted);
  }
  WriterReport Report(const Controller& c) const {
    std::array<WriterReport, CommandArbiter::kCapacity> all;
    const std::size_t n = arbiter.Writers(all);
    for (std::size_t i = 0; i < n; ++i) if (all[i].writer == c.id) return all[i];
    ADD_FAILURE() << "no report for " << c.id.ToString();
    return {};
  }
};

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

TEST_F(CommandArbiterTest, AForgedSourceIdChangesNothing) {
  Running();
  // Another writer claims the primary's source_id and steers 0.5 N·m off.
  const Controller forger{Writer(5), 11, 100, 1, 0.5};
  EXPECT_EQ(Run(100, {&forger, &primary, &standby}, primary), 100);
  EXPECT_EQ(arbiter.commander_source_id(), 11u);
  EXPECT_EQ(arbiter.commander(), primary.id);
  EXPECT_EQ(Report(forger).standing, Standing::kDisagreeing);
  EXPECT_TRUE(Report(forger).shares_source_id && Report(primary).shares_source_id);
  EXPECT_EQ(arbiter.last_disagreeing(), forger.id);
  EXPECT_EQ(arbiter.counts().foreign, 97u);  // every command after the third disagreement
  EXPECT_EQ(arbiter.counts().changes, 0u);
}

TEST_F(CommandArbiterTest, AnImpostorClaimingStrength1000WhileTheControllerAnswersChangesNothing) {
  Running();
  // One steering +1.5 N·m, and one computing the law exactly (it can: it reads the states).
  const Controller steering{Writer(6), 666, 1000, 0, 1.5}, mimic{Writer(7), 667, 1000};
  EXPECT_EQ(Run(300, {&steering, &mimic, &primary, &standby}, primary), 300);
  EXPECT_EQ(arbiter.commander(), primary.id);
  EXPECT_EQ(arbiter.counts().changes, 0u);
  EXPECT_EQ(Report(steering).standing, Standing::kDisagreeing);
  EXPECT_GT(arbiter.counts().foreign, 290u);
  // The mimic is indistinguishable from a controller, and steers like one (the limit
  // without DDS Security, docs/arbitration.md).
  EXPECT_EQ(Report(mimic).standing, Standing::kVetted);
}

TEST_F(CommandArbiterTest, ADisagreeingStandbyIsNeverPromotedAndIsReported) {
  Controller off = standby;
  off.bias = 0.3;
  ASSERT_EQ(Run(1, {&primary}, primary), 1);
  EXPECT_EQ(Run(10, {&primary, &off}, primary), 10);
  EXPECT_EQ(Report(off).standing, Standing::kDisagreeing);
  EXPECT_NEAR(Report(off).last_difference, 0.3, 1e-9);
  EXPECT_EQ(arbiter.last_disagreeing(), off.id);
  EXPECT_EQ(arbiter.counts().reported, 1u);
  // The primary dies: the disagreeing standby's commands are still never applied.
  for (int k = 0; k < 50; ++k) EXPECT_FALSE(Period({&off}).applied()) << k;
  EXPECT_EQ(arbiter.commander(), primary.id);
  EXPECT_EQ(Report(off).foreign, 57u);
}

TEST_F(CommandArbiterTest, ADoubtfulStandbyIsNotPromotedEither) {
  Running();
  Controller once = standby;
  once.bias = 0.3;
  EXPECT_EQ(Run(1, {&primary, &once}, primary), 1);  // one disagreement: not reported
  EXPECT_EQ(Report(standby).standing, Standing::kDoubtful);
  EXPECT_EQ(arbiter.counts().reported, 0u);
  // The primary dies: not even once it has missed long enough for an unvetted standby.
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(Period({&standby}).applied()) << k;
}

TEST_F(CommandArbiterTest, TwoHonestControllersOutvoteAnImpostor) {
  Running();
  const Controller impostor{Writer(8), 88, 1000, 1, 0.3};
  EXPECT_EQ(Run(50, {&impostor, &primary, &standby}, primary), 50);
  // The primary dies; the impostor, stronger, is also offering, and so is a new one that
  // was never compared: the vetted standby takes charge in that period.
  const Controller fresh{Writer(9), 99, 1000};
  Begin();
  Send(impostor);
  Send(fresh);
  Send(standby);
  EXPECT_EQ(arbiter.Decide().writer, standby.id);
  EXPECT_EQ(Run(50, {&impostor, &standby}, standby), 50);
  EXPECT_EQ(Report(impostor).standing, Standing::kDisagreeing);
  EXPECT_EQ(arbiter.counts().changes, 1u);
}

TEST_F(CommandArbiterTest, ALiveSwapsBlendIsNoDisagreement) {
  Running();
  // The gain doubles, blended in over 10 periods; the standby swaps 3 periods after the
  // primary. Their answers differ by more than the tolerance meanwhile.
  const auto blend = [](int j) { return j <= 0 ? 1.0 : j > 10 ? 2.0 : 1.0 + j / 11.0; };
  for (int j = 1; j <= 40; ++j) {
    primary.gain = blend(j);
    standby.gain = blend(j - 3);
    primary.schedule = j >= 1 ? "doubled" : "paper";
    standby.schedule = j >= 4 ? "doubled" : "paper";
    ASSERT_EQ(Run(1, {&primary, &standby}, primary), 1) << j;
  }
  EXPECT_GT(Report(standby).excused, 0u) << "the blend never exceeded the tolerance";
  EXPECT_EQ(Report(standby).disagreements, 0u);
  EXPECT_EQ(Report(standby).standing, Standing::kVetted);
  EXPECT_EQ(Period({&standby}).outcome, Outcome::kFailover);  // a kill right after a swap
}

TEST_F(CommandArbiterTest, AStandbyOnOtherGainsIsReported) {
  // Not a swap: the standby was started with another schedule. Reported, not promoted.
  Controller other = standby;
  other.gain = 2;
  other.schedule = "other";
  ASSERT_EQ(Run(1, {&primary}, primary), 1);
  EXPECT_EQ(Run(60, {&primary, &other}, primary), 60);
  EXPECT_EQ(Report(other).standing, Standing::kDisagreeing);
  // Nor does a change of schedule_id alone excuse it for longer than a swap's window.
  Controller hiding{Writer(4), 44, 50, 2, 0, "other"};
  EXPECT_EQ(Run(1, {&primary, &hiding}, primary), 1);
  hiding.schedule = "paper";
  EXPECT_EQ(Run(120, {&primary, &hiding}, primary), 120);
  EXPECT_EQ(Report(hiding).standing, Standing::kDisagreeing);
  EXPECT_GE(Report(hiding).excused, 40u);
}

TEST_F(CommandArbiterTest, OneLateCommandOfTheCommanderHandsANewcomerNothing) {
  ASSERT_EQ(Run(20, {&primary}, primary), 20);
  // A writer never compared joins just as the primary is late once.
  const Controller newcomer{Writer(3), 33, 1000};
  EXPECT_EQ(Period({&newcomer}).outcome, Outcome::kMissing);
  EXPECT_EQ(Run(3, {&primary, &newcomer}, primary), 3);
  // The primary dies with only an unvetted standby: one period is missed, then it steers.
  EXPECT_EQ(Period({&newcomer}).outcome, Outcome::kMissing);
  const Decision d = Period({&newcomer});
  EXPECT_EQ(d.outcome, Outcome::kFailover);
  EXPECT_EQ(d.writer, newcomer.id);
}

TEST_F(CommandArbiterTest, AFullTableKeepsTheCommanderAndTheVettedStandby) {
  Running();
  // A churn of new writers, four a period, each answering 0.3 N·m off.
  std::uint16_t n = 1000;
  for (int k = 0; k < 50; ++k) {
    Begin();
    for (int i = 0; i < 4; ++i) {
      const Controller churn{Writer(n), n, 2000, 1, 0.3};
      ++n;
      Send(churn);
    }
    Send(primary);
    Send(standby);
    ASSERT_EQ(arbiter.Decide().writer, primary.id) << k;
  }
  EXPECT_GT(arbiter.counts().evictions, 100u);
  EXPECT_EQ(Report(standby).standing, Standing::kVetted);
  EXPECT_EQ(Period({&standby}).writer, standby.id);
  // A silent writer is the first to go: the dead primary's slot, once forgotten.
  EXPECT_EQ(Run(150, {&standby}, standby), 150);
  const Controller late{Writer(250), 250, 50};
  for (int k = 0; k < 8; ++k) {
    const Controller filler{Writer(static_cast<std::uint16_t>(200 + k)), 200, 50};
    Begin();
    Send(filler);
    Send(late);
    Send(standby);
    ASSERT_EQ(arbiter.Decide().writer, standby.id);
  }
  std::array<WriterReport, CommandArbiter::kCapacity> all;
  const std::size_t count = arbiter.Writers(all);
  EXPECT_TRUE(std::none_of(all.begin(), all.begin() + count,
                           [&](const WriterReport& r) { return r.writer == primary.id; }));
  // A controller that joined while the table was full kept its slot against later newcomers.
  EXPECT_EQ(Report(late).answers, 8u);
}

TEST_F(CommandArbiterTest, ANewcomerIsRefusedRatherThanDisplaceAVettedStandby) {
  // Seven vetted standbys beside the commander: the table is full of writers that keep the
  // bicycle up, and a new one is counted, not let in.
  std::vector<Controller> standbys;
  for (std::uint16_t i = 0; i < 7; ++i) standbys.push_back({Writer(20 + i), 20u + i, 50});
  ASSERT_EQ(Run(1, {&primary}, primary), 1);
  for (int k = 0; k < 20; ++k) {
    Begin();
    Send(primary);
    for (const Controller& c : standbys) Send(c);
    ASSERT_EQ(arbiter.Decide().writer, primary.id);
  }
  const Controller newcomer{Writer(40), 40, 1000};
  EXPECT_EQ(Run(5, {&newcomer, &primary}, primary), 5);
  EXPECT_EQ(arbiter.counts().refused, 5u);
  EXPECT_EQ(arbiter.counts().evictions, 0u);
  for (const Controller& c : standbys) EXPECT_EQ(Report(c).standing, Standing::kVetted);
}

TEST_F(CommandArbiterTest, TheSameTorqueSentAgainIsADuplicateNotAConflict) {
  Running();
  // A flood repeats one answer with a new send time each time: the same answer, not a twin.
  Begin();
  Command again = primary.Answer(seq);
  again.sent_time_ns += 1000;
  arbiter.Offer(primary.id, again);
  Send(primary);
  EXPECT_EQ(arbiter.Decide().writer, primary.id);
  EXPECT_EQ(Report(primary).duplicates, 1u);
  EXPECT_EQ(Report(primary).conflicts, 0u);
}

TEST_F(CommandArbiterTest, TwoDifferentAnswersUnderOneWriterAreBothVoid) {
  Running();
  // Raw RTPS can forge a GUID: the primary's then gives two answers to one state. The plant
  // cannot tell the forged one: neither is applied, the vetted standby's is.
  Begin();
  Command forged = primary.Answer(seq);
  forged.torque += 1;
  arbiter.Offer(primary.id, forged);
  Send(primary);
  Send(standby);
  EXPECT_EQ(arbiter.Decide().writer, standby.id);
  EXPECT_EQ(Report(primary).conflicts, 1u);
  // So is a late answer with a twin: the next period, answered by no one, applies neither.
  EXPECT_EQ(Run(5, {&standby}, standby), 5);
  Begin();
  Begin();
  arbiter.Offer(standby.id, forged = standby.Answer(seq - 1));
  forged.torque += 1;
  arbiter.Offer(standby.id, forged);
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
}

TEST_F(CommandArbiterTest, AFailsafeRequestAnswersNoState) {
  Running();
  // The primary lost the states (it repeats the last one it answered): the standby steers.
  Begin();
  Command failsafe = primary.Answer(seq - 1);
  failsafe.torque = 0;
  failsafe.failsafe = true;
  arbiter.Offer(primary.id, failsafe);
  Send(standby);
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kFailover);
  // Alone in charge, a controller that fails safe gets the zero torque it asks for.
  Begin();
  failsafe = standby.Answer(seq - 30);
  failsafe.torque = 0.7;  // not what a controller sends; zero is applied all the same
  failsafe.failsafe = true;
  arbiter.Offer(standby.id, failsafe);
  const Decision d = arbiter.Decide();
  EXPECT_EQ(d.outcome, Outcome::kFailsafe);
  EXPECT_EQ(d.command.torque, 0.0);
  EXPECT_EQ(arbiter.counts().failsafe_commands, 2u);
}

TEST_F(CommandArbiterTest, InvalidTorquesAndUnnamedWritersAnswerNothing) {
  ASSERT_EQ(Run(5, {&primary}, primary), 5);
  Begin();
  Command nan = primary.Answer(seq), huge = standby.Answer(seq);
  nan.torque = NAN;
  huge.torque = 1e6;
  arbiter.Offer(primary.id, nan);
  arbiter.Offer(standby.id, huge);
  arbiter.Offer(WriterId{}, standby.Answer(seq));
  EXPECT_EQ(arbiter.Decide().outcome, Outcome::kMissing);
  EXPECT_EQ(arbiter.counts().invalid, 2u);
  EXPECT_EQ(arbiter.counts().unnamed, 1u);
}

TEST(CommandArbiterConfig, OutOfRangeSettingsAreRefusedByName) {
  const auto refused = [](void (*set)(ArbiterConfig&), const std::string& name) {
    ArbiterConfig c;
    set(c);
    try {
      CommandArbiter a(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(name) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(refused([](ArbiterConfig& c) { c.agree_abs_tolerance = -1; }, "agree_abs_tolerance"));
  EXPECT_TRUE(refused([](ArbiterConfig& c) { c.agree_rel_tolerance = NAN; }, "agree_rel_tolerance"));
  EXPECT_TRUE(refused([](ArbiterConfig& c) { c.report_after_disagreements = 65; },
                      "report_after_disagreements"));
  EXPECT_TRUE(refused([](ArbiterConfig& c) { c.late_max_age_periods = 8; }, "late_max_age_periods"));
  EXPECT_TRUE(refused([](ArbiterConfig& c) { c.vet_after_agreements = 0; }, "vet_after_agreements"));
  CommandArbiter a;
  a.BeginPeriod(1, TimeOf(1));
  EXPECT_THROW(a.BeginPeriod(2, TimeOf(1)), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::plant
