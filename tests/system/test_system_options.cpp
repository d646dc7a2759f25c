// Every numeric option of every command, at and beyond the edges of its range, and the live
// session's ends: a value out of range is a usage error (exit 2) naming the option and its range,
// found before any work; thread counts are capped; `live --idle-exit` counts from the start; a
// touch still open when the stream ends is decided.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "tests/system/harness.hpp"

namespace ta::system_test {
namespace {

// What an option accepts: an integer or a number in [lo, hi], or a 64-bit seed.
enum class Kind { Integer, Number, Seed };
struct OptionRange {
  std::string command;
  std::vector<std::string> required;  // other arguments the command needs (never reached)
  std::string option;
  Kind kind;
  double lo = 0, hi = 0;
};

// Every numeric option of every command (`grep -n add_option app/`), with its documented range.
std::vector<OptionRange> everyNumericOption(const Corpus& c, const fs::path& out) {
  const std::string model = c.model.string(), o = out.string();
  const std::vector<std::string> none;
  std::vector<OptionRange> t;
  auto integer = [&](const std::string& cmd, const std::vector<std::string>& req,
                     const std::string& opt, double lo, double hi) {
    t.push_back({cmd, req, opt, Kind::Integer, lo, hi});
  };
  auto number = [&](const std::string& cmd, const std::vector<std::string>& req,
                    const std::string& opt, double lo, double hi) {
    t.push_back({cmd, req, opt, Kind::Number, lo, hi});
  };
  auto seed = [&](const std::string& cmd, const std::vector<std::string>& req,
                  const std::string& opt) {
    t.push_back({cmd, req, opt, Kind::Seed});
  };
  // The forest and cross-validation options, shared by the commands that train.
  auto analysis = [&](const std::string& cmd, const std::vector<std::string>& req, bool mtry,
                      bool folds) {
    integer(cmd, req, "--trees", 1, 100000);
    if (mtry) integer(cmd, req, "--mtry", 0, 100000);
    if (folds) integer(cmd, req, "--folds", 2, 1000);
    seed(cmd, req, "--seed");
    integer(cmd, req, "--threads", 0, 1024);
  };
  analysis("cv", none, true, true);
  integer("cv", none, "--max-depth", 0, 10000);
  integer("cv", none, "--min-node-size", 1, 1000000);
  integer("cv", none, "--permutations", 0, 1000000);
  integer("features", none, "--folds", 2, 1000);
  seed("features", none, "--seed");
  integer("features", none, "--threads", 0, 1024);
  const std::vector<std::string> trainReq = {"-o", o};
  analysis("train", trainReq, true, false);
  seed("train", trainReq, "--sim-seed");
  integer("train", trainReq, "--participants", 0, 10000);
  analysis("early", none, false, true);
  number("early", none, "--fractions", 0, 1);
  seed("early", none, "--sim-seed");
  integer("early", none, "--participants", 0, 10000);
  analysis("report", none, true, true);
  integer("report", none, "--importance-trees", 1, 100000);
  integer("report", none, "--bootstrap", 0, 1000000);
  integer("report", none, "--permutations", 0, 1000000);
  integer("report", none, "--seeds", 1, 1000);
  const std::vector<std::string> planReq = {"-q"};
  integer("plan", planReq, "--participants", 2, 10000);
  number("plan", planReq, "--trial-scales", 0.05, 100);
  integer("plan", planReq, "--sensors", 8, 4096);
  integer("plan", planReq, "--trees", 1, 100000);
  integer("plan", planReq, "--folds", 2, 1000);
  seed("plan", planReq, "--seed");
  integer("plan", planReq, "--threads", 0, 1024);
  number("plan", planReq, "--difference", 0.0001, 1);
  number("plan", planReq, "--alpha", 0.0001, 0.5);
  integer("plan", planReq, "--bootstrap", 1, 1000000);
  integer("learning-curve", none, "--steps", 1, 10000);
  number("learning-curve", none, "--trial-fractions", 0.01, 1);
  integer("learning-curve", none, "--groups", 2, 10000);
  integer("learning-curve", none, "--trees", 1, 100000);
  seed("learning-curve", none, "--seed");
  integer("learning-curve", none, "--threads", 0, 1024);
  integer("learning-curve", none, "--bootstrap", 1, 1000000);
  analysis("compare", none, false, true);
  integer("compare", none, "--bootstrap", 1, 100000);
  integer("haart", none, "--folds", 2, 1000);
  seed("haart", none, "--seed");
  integer("haart", none, "--threads", 0, 1024);
  integer("haart", none, "--trees", 1, 100000);
  number("haart", none, "--windows", 0, 3600);
  number("haart", none, "--mtry", 0.01, 100);
  integer("haart", none, "--rocket-features", 1, 1000);
  const std::vector<std::string> haartReq = {c.dir.string(), "-o", o};
  integer("import-haart", haartReq, "--max-frames", 0, 100000000);
  integer("import-haart", haartReq, "--threads", 0, 1024);
  integer("import-haart", haartReq, "--compress", 0, 9);
  integer("import", {(c.dir / "manifest.csv").string(), "-o", o}, "--compress", 0, 9);
  const std::vector<std::string> liveReq = {"--model", model, "--listen", "stdio"};
  number("live", liveReq, "--alpha", 0, 1);
  number("live", liveReq, "--window", 0, 3600);
  integer("live", liveReq, "--update-every", 1, 1000000);
  number("live", liveReq, "--min-touch", 0, 3600);
  number("live", liveReq, "--offset", 0.01, 60);
  number("live", liveReq, "--pressure-threshold", 1e-6, 1e9);
  number("live", liveReq, "--accel-threshold", 1e-6, 1000);
  number("live", liveReq, "--duration", 0, 1e7);
  number("live", liveReq, "--idle-exit", 0, 1e7);
  const std::vector<std::string> streamReq = {"--to", "stdio", "--quiet"};
  number("stream", streamReq, "--speed", 0, 10000);
  number("stream", streamReq, "--rest", 0, 3600);
  integer("stream", streamReq, "--first", 0, 1000000000);
  integer("stream", streamReq, "--count", 0, 1000000000);
  seed("stream", streamReq, "--seed");
  integer("stream", streamReq, "--participants", 0, 10000);
  number("stream", streamReq, "--lead", 0, 3600);
  const std::vector<std::string> recordReq = {"--participant", "P01", "--input", "stdio", "-o", o};
  number("record", recordReq, "--stall", 0.05, 3600);
  number("record", recordReq, "--offset", 0.01, 60);
  number("record", recordReq, "--pressure-threshold", 1e-6, 1e9);
  number("record", recordReq, "--accel-threshold", 1e-6, 1000);
  integer("trim", {o, "T"}, "--first", 0, int64_t(1) << 40);
  integer("trim", {o, "T"}, "--last", 0, int64_t(1) << 40);
  const std::vector<std::string> simReq = {"-o", o, "--quiet"};
  number("simulate", simReq, "--speed", 0, 10000);
  integer("simulate", simReq, "--count", 0, 1000000000);
  integer("simulate", simReq, "--compression", 0, 9);
  seed("simulate", simReq, "--seed");
  integer("simulate", simReq, "--participants", 1, 10000);
  number("simulate", simReq, "--scale", 0, 100);
  number("simulate", simReq, "--sample-rate", 5, 2000);
  number("simulate", simReq, "--affect-strength", 0, 10);
  number("simulate", simReq, "--gesture-choice", 0, 10);
  integer("simulate", simReq, "--sensors", 1, 4096);
  number("simulate", simReq, "--sensor-size", 0.01, 10);
  number("simulate", simReq, "--noise", 0, 100);
  integer("simulate", simReq, "--dead-sensors", 0, 4096);
  integer("simulate", simReq, "--weak-sensors", 0, 4096);
  number("simulate", simReq, "--participant-variability", 0, 10);
  number("simulate", simReq, "--trial-variability", 0, 10);
  number("simulate", simReq, "--negative-distinctness", 0, 10);
  integer("simulate", simReq, "--sim-threads", 0, 1024);
  for (const std::string cmd : {"gui", "screenshot"}) {
    const std::vector<std::string> req =
        cmd == std::string("screenshot") ? std::vector<std::string>{"--out", o} : none;
    analysis(cmd, req, true, true);
    integer(cmd, req, "--importance-trees", 1, 100000);
    number(cmd, req, "--scale", 0.5, 4);
    integer(cmd, req, "--permutations", 0, 1000000);
  }
  integer("gui", none, "--preview-trees", 0, 100000);
  number("gui", none, "--quit-after", 0, 1e7);
  number("gui", {"--record-input", "stdio"}, "--record-after", 0, 3600);
  integer("screenshot", {"--out", o}, "--live-trees", 0, 100000);
  integer("screenshot", {"--out", o}, "--early-folds", 0, 1000);
  const std::vector<std::string> compareReq = {"--out", o, "--compare", o};
  number("screenshot", compareReq, "--tolerance", 0, 1);
  integer("screenshot", compareReq, "--channel-threshold", 0, 255);
  number("screenshot", {"--out", o, "--view", "live"}, "--animate", 0.1, 600);
  number("screenshot", {"--out", o, "--view", "live", "--animate", "1"}, "--fps", 1, 50);
  number("report", {"--json", "--compare", o}, "--tolerance", 0, 1e9);
  integer("demo", none, "--trees", 1, 100000);
  integer("demo", none, "--touches", 1, 1000);
  seed("demo", none, "--seed");
  number("demo", none, "--speed", 0.1, 100);
  number("demo", none, "--scale", 0.5, 4);
  integer("demo", {"--out", o}, "--frames", 1, 100000);
  number("demo", none, "--fps", 1, 120);
  return t;
}

// The shortest form that reads back as `v` (as the error messages print a range).
std::string text(double v) {
  char b[64];
  return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
}

std::string text(const OptionRange& r, double v) {
  return r.kind == Kind::Number ? text(v) : std::to_string(int64_t(v));
}

// Values every option refuses, and those beyond this one's range.
std::vector<std::string> badValues(const OptionRange& r) {
  std::vector<std::string> v = {"nan", "inf", "-inf", "1e308", "99999999999999999999", "abc", ""};
  switch (r.kind) {
    case Kind::Seed:
      v.insert(v.end(), {"-1", "1.5", "1e18", "18446744073709551616"});
      break;
    case Kind::Integer:
      v.insert(v.end(),
               {text(r, r.lo - 1), text(r, r.hi + 1), "1e18", "1.5", "-9223372036854775809"});
      break;
    case Kind::Number:
      v.insert(v.end(), {"-1e308", text(r.hi * 2), "1e18", "NaN", "0x10"});
      if (r.lo > 0)
        v.push_back(text(r.lo / 2));
      else
        v.push_back("-1");
      break;
  }
  return v;
}

// The documented range as the error states it.
std::string rangeText(const OptionRange& r) {
  if (r.kind == Kind::Seed) return "0..18446744073709551615";
  return text(r, r.lo) + "..";
}

Limits quick() {
  Limits l;
  l.seconds = 20;  // a refused value takes milliseconds; an accepted one would start working
  return l;
}

TEST(SystemOptions, EveryNumericOptionRefusesValuesOutOfItsRange) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  int cases = 0;
  std::set<std::string> commands;
  const std::vector<OptionRange> table = everyNumericOption(c, s / "out");
  for (const OptionRange& r : table) {
    commands.insert(r.command);
    for (const std::string& value : badValues(r)) {
      std::vector<std::string> args = {r.command};
      args.insert(args.end(), r.required.begin(), r.required.end());
      args.push_back(r.option + "=" + value);  // so "-inf" is a value, not short options
      const Outcome o =
          expectRefusedLeavingNothing(args, s.dir(), {r.option, rangeText(r)}, quick());
      EXPECT_EQ(o.code, 2) << describe(o);
      ++cases;
    }
  }
  EXPECT_EQ(commands.size(), 19u);
  RecordProperty("cases", cases);
  std::printf("[ options ] %d out-of-range values of %zu options of %zu commands refused\n", cases,
              table.size(), commands.size());
}

// The table above is every numeric option: `--help` of every command shows a range beside each
// option whose value is a number (CLI11 prints "TYPE:RANGE"), and the table holds each of them.
TEST(SystemOptions, EveryNumericOptionInTheHelpHasARangeAndIsInTheTable) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  std::set<std::pair<std::string, std::string>> table;
  for (const OptionRange& r : everyNumericOption(c, s / "out"))
    table.insert({r.command, r.option});
  const Outcome top = runTouchaffect({"--help"}, s.dir(), quick());
  std::vector<std::string> commands;
  bool inSubcommands = false;
  for (const std::string& line : lines(top.out)) {
    if (line.rfind("Subcommands:", 0) == 0)
      inSubcommands = true;
    else if (inSubcommands && line.size() > 2 && line[0] == ' ')
      commands.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  ASSERT_GE(commands.size(), 15u) << top.out;
  int numeric = 0;
  for (const std::string& cmd : commands) {
    const Outcome help = runTouchaffect({cmd, "--help"}, s.dir(), quick());
    EXPECT_EQ(help.code, 0) << describe(help);
    for (const std::string& line : lines(help.out)) {
      std::istringstream in(line);
      std::string names, type;
      in >> names >> type;
      if (names.rfind("-", 0) != 0) continue;
      const std::string base = type.substr(0, type.find(':'));
      if (base != "INT" && base != "UINT" && base != "FLOAT") continue;
      ++numeric;
      const std::string option = names.substr(names.rfind(',') + 1);
      EXPECT_NE(type.find(':'), std::string::npos) << cmd << ": " << line << " has no range";
      EXPECT_TRUE(table.count({cmd, option})) << cmd << " " << option << " is not in the table";
    }
  }
  EXPECT_EQ(size_t(numeric), table.size());
}

// The edges themselves are accepted: each option's lowest and highest values parse (a command
// that then has no input to work on fails, with exit 1, never 2).
TEST(SystemOptions, TheEdgesOfEveryRangeAreAccepted) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  for (const OptionRange& r : everyNumericOption(c, s / "out")) {
    if (r.command != "live") continue;  // every other command would do its whole work here
    for (const double edge : {r.lo, r.hi}) {
      std::vector<std::string> args = {r.command};
      args.insert(args.end(), r.required.begin(), r.required.end());
      args.insert(args.end(), {r.option, text(r, edge)});
      const Outcome o = runTouchaffect(args, s.dir(), quick());  // stdin: /dev/null, EOF at once
      EXPECT_EQ(o.code, 0) << describe(o);
    }
  }
}

TEST(SystemOptions, LiveOffsetThatOnceCrashedIsAUsageError) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  for (const std::string value : {"1e18", "1e308", "inf", "nan", "1e9", "1e17", "0"}) {
    const Outcome o = expectRefusedLeavingNothing(
        {"live", "--model", c.model.string(), "--listen", "stdio", "--offset", value}, s.dir(),
        {"--offset", "0.01..60"}, quick());
    EXPECT_EQ(o.code, 2);
  }
}

TEST(SystemOptions, SeedsOutOfRangeAreUsageErrorsNotSaturated) {
  TA_REQUIRE_BINARY();
  Scratch s;
  for (const std::string value : {"99999999999999999999", "-1", "18446744073709551616"}) {
    const Outcome o = expectRefusedLeavingNothing({"cv", "--seed", value}, s.dir(),
                                                  {"--seed", "0..18446744073709551615"}, quick());
    EXPECT_EQ(o.code, 2);
  }
}

TEST(SystemOptions, StreamRestNanIsRefusedInsteadOfSendingNothing) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const Outcome o = expectRefusedLeavingNothing(
      {"stream", c.study.string(), "--to", "stdio", "--rest", "nan"}, s.dir(), {"--rest"}, quick());
  EXPECT_EQ(o.code, 2);
  EXPECT_TRUE(o.out.empty());
}

// A thousand threads asked for: the pool runs as many as the cores (a thread per request would
// reserve 8 GB of stacks, beyond the harness's 4 GB address space); above 1024, a usage error.
TEST(SystemOptions, ThreadCountsAreCappedToTheCores) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  Limits l;
  l.seconds = 120;
  const Outcome ok = runTouchaffect(
      {"cv", c.study.string(), "--trees", "5", "--threads", "1024", "--json", "-q"}, s.dir(), l);
  expectSuccess(ok);
  EXPECT_NE(ok.out.find("accuracy"), std::string::npos) << ok.out.substr(0, 300);
  for (const std::string value : {"100000", "1025", "-1"}) {
    const Outcome o = expectRefusedLeavingNothing({"cv", c.study.string(), "--threads", value},
                                                  s.dir(), {"--threads", "0..1024"}, quick());
    EXPECT_EQ(o.code, 2);
  }
}

// No frame ever arrives: --idle-exit counts from the start.
TEST(SystemOptions, LiveIdleExitCountsFromTheStart) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  Limits l;
  l.seconds = 15;
  for (const std::string listen : {"udp://127.0.0.1:0", "tcp://127.0.0.1:0"}) {
    const Outcome o = runTouchaffect(
        {"live", "--model", c.model.string(), "--listen", listen, "--idle-exit", "1"}, s.dir(), l);
    expectSuccess(o);
    EXPECT_LT(o.seconds, 10) << describe(o);
    EXPECT_NE(o.err.find("0 frames"), std::string::npos) << o.err;
  }
}

// Sample cells too small for float32 round (to a subnormal or to 0) as the formats document
// says; only magnitudes beyond float32's largest are refused, naming the cell.
TEST(SystemOptions, TinySamplesRoundAndHugeOnesAreRefused) {
  TA_REQUIRE_BINARY();
  Scratch s;
  auto study = [&](const std::string& cell) {
    spit(s / "manifest.csv",
         "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE,t1.csv\n"
         "t2,P01,e1,PAT,t2.csv\n");
    spit(s / "t1.csv", "time,fsr1,fsr2\n0,1,2\n0.02," + cell + ",3\n0.04,1e-40,-1e-50\n");
    spit(s / "t2.csv", "time,fsr1,fsr2\n0,4,2\n0.02,5,3\n0.04,6,1\n");
  };
  study("1e-50");
  const Outcome ok = runTouchaffect(
      {"import", (s / "manifest.csv").string(), "-o", (s / "tiny.h5").string()}, s.dir(), quick());
  expectSuccess(ok);
  fs::remove(s / "tiny.h5");
  study("1e39");
  expectRefusedLeavingNothing(
      {"import", (s / "manifest.csv").string(), "-o", (s / "huge.h5").string()}, s.dir(),
      {"t1.csv:3", "1e39", "float32"}, quick());
}

// --- a touch still open when the stream ends -------------------------------------------------

struct FrameFile {
  std::vector<std::string> frames;  // the F lines, in order
  std::string end;                  // the E line
  double rate = 0;                  // frames per second, from the timestamps
};

FrameFile parseFrames(const std::string& text) {
  FrameFile f;
  std::vector<double> times;
  for (const std::string& line : lines(text)) {
    if (line[0] == 'F') {
      f.frames.push_back(line);
      std::istringstream in(line);
      std::string tag;
      double seq = 0, us = 0;
      in >> tag >> seq >> us;
      times.push_back(us);
    } else if (line[0] == 'E') {
      f.end = line;
    }
  }
  if (times.size() > 1) f.rate = 1e6 / (times[1] - times[0]);
  return f;
}

std::string join(const std::vector<std::string>& frames, size_t count, const std::string& tail) {
  std::string s;
  for (size_t i = 0; i < count && i < frames.size(); ++i)
    s += frames[i] + "\n";
  return s + tail;
}

struct LiveRun {
  Outcome outcome;
  std::vector<std::string> decisions;  // the touch_end JSON lines
  int touches = -1;                    // as counted in --stats-json
};

LiveRun liveOn(const std::string& frames, const Scratch& s, const std::string& name) {
  const Corpus& c = corpus();
  spit(s / (name + ".txt"), frames);
  Limits l;
  l.seconds = 60;
  l.stdinPath = (s / (name + ".txt")).string();
  LiveRun r;
  const fs::path stats = s / (name + ".json");
  r.outcome = runTouchaffect({"live", "--model", c.model.string(), "--listen", "stdio", "--json",
                              "--stats-json", stats.string()},
                             s.dir(), l);
  for (const std::string& line : lines(r.outcome.out))
    if (line.find("\"touch_end\"") != std::string::npos) r.decisions.push_back(line);
  const std::string j = slurp(stats);
  const auto at = j.find("\"touches\":");
  if (at != std::string::npos) r.touches = std::stoi(j.substr(at + 10));
  return r;
}

// One trial of the corpus as the virtual robot streams it (3 s of rest before and after), whose
// whole stream live decides as exactly one touch.
struct OneTouch {
  FrameFile file;
  size_t restFrames = 0, trialFrames = 0;
  std::string decision;  // the full stream's touch_end line
};

OneTouch oneTouchTrial(const Scratch& s) {
  const Corpus& c = corpus();
  for (int first = 0; first < 12; ++first) {
    const Outcome streamed =
        runTouchaffect({"stream", c.study.string(), "--to", "stdio", "--speed", "0", "--quiet",
                        "--count", "1", "--first", std::to_string(first)},
                       s.dir());
    if (streamed.code != 0) break;
    OneTouch t;
    t.file = parseFrames(streamed.out);
    t.restFrames = size_t(std::llround(3 * t.file.rate));
    if (t.file.frames.size() <= 2 * t.restFrames + 10) continue;
    t.trialFrames = t.file.frames.size() - 2 * t.restFrames;
    const LiveRun whole = liveOn(join(t.file.frames, t.file.frames.size(), t.file.end + "\n"), s,
                                 "whole" + std::to_string(first));
    if (whole.decisions.size() != 1 || whole.touches != 1) continue;
    if (whole.decisions[0].find("\"emotion\"") == std::string::npos) continue;  // too short
    t.decision = whole.decisions[0];
    return t;
  }
  ADD_FAILURE() << "no trial of the corpus streams as exactly one decided touch";
  return {};
}

TEST(SystemOptions, ATouchOpenAtTheEndOfTheStreamIsDecided) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const OneTouch t = oneTouchTrial(s);
  ASSERT_FALSE(t.decision.empty());
  const size_t middle = t.restFrames + t.trialFrames / 2;
  // EOF in the middle of the touch, and an end-of-stream frame there: counted and decided.
  for (const std::string& tail : {std::string(), t.file.end + "\n"}) {
    const LiveRun r = liveOn(join(t.file.frames, middle, tail), s, "cut");
    expectSuccess(r.outcome);
    EXPECT_EQ(r.touches, 1) << r.outcome.err;
    ASSERT_EQ(r.decisions.size(), 1u) << "the open touch was counted but not decided\n"
                                      << r.outcome.out;
    EXPECT_NE(r.decisions[0].find("\"emotion\""), std::string::npos) << r.decisions[0];
  }
  // Half a second into the rest after the touch (before its 1.5 s offset is seen): the decision is
  // the one the whole stream gives, where the offset followed.
  const size_t afterTouch = t.restFrames + t.trialFrames + size_t(std::llround(0.5 * t.file.rate));
  for (const std::string& tail : {std::string(), t.file.end + "\n"}) {
    const LiveRun r = liveOn(join(t.file.frames, afterTouch, tail), s, "rest");
    expectSuccess(r.outcome);
    ASSERT_EQ(r.decisions.size(), 1u) << r.outcome.out;
    EXPECT_EQ(r.decisions[0], t.decision);
  }
}

}  // namespace
}  // namespace ta::system_test
