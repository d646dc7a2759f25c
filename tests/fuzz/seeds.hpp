#pragma once
// Seed corpora written from the library's own writers (so seeds follow the formats as they
// evolve): valid inputs of every kind the parsers accept, small enough to mutate quickly.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/forest/forest.hpp"
#include "core/live/recognizer.hpp"
#include "core/live/stream_protocol.hpp"
#include "core/simulator/simulator.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_import.hpp"
#include "io/live_model.hpp"
#include "io/study_h5.hpp"
#include "tests/fuzz/target_csv.hpp"

namespace ta::fuzz {

inline void writeSeed(const std::filesystem::path& dir, const std::string& name,
                      std::string_view bytes) {
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline std::vector<Frame> seedFrames(int count, int channels, bool accel) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    Frame f;
    f.sequence = uint32_t(100 + i);
    f.timestampUs = 20000ull * uint64_t(i);
    f.flags = i == 0 ? kFrameFlagRestart : 0;
    for (int c = 0; c < channels; ++c)
      f.pressure.push_back(float((c * 37 + i * 11) % 1024));
    if (accel) f.accel = {0.01f * float(i), -0.02f, 0.98f};
    frames.push_back(std::move(f));
  }
  return frames;
}

inline void writeStreamSeeds(const std::filesystem::path& corpus) {
  struct Case {
    const char* name;
    int count, channels;
    bool accel;
  };
  for (const Case& c :
       {Case{"five_frames_56ch_accel", 5, 56, true}, Case{"three_frames_4ch", 3, 4, false},
        Case{"one_frame_100ch", 1, 100, false}}) {
    std::vector<Frame> frames = seedFrames(c.count, c.channels, c.accel);
    std::vector<uint8_t> bin{0};  // first byte: chunking selector of the binary target
    std::string text;
    for (const Frame& f : frames) {
      encodeFrame(f, bin);
      text += encodeFrameText(f);
    }
    Frame end;
    end.type = FrameType::EndOfStream;
    end.sequence = frames.back().sequence + 1;
    end.timestampUs = frames.back().timestampUs + 20000;
    encodeFrame(end, bin);
    text += encodeFrameText(end);
    writeSeed(corpus / "stream_binary", c.name,
              std::string_view(reinterpret_cast<const char*>(bin.data()), bin.size()));
    bin[0] = 13;  // chunked variant
    writeSeed(corpus / "stream_binary", std::string(c.name) + "_chunked",
              std::string_view(reinterpret_cast<const char*>(bin.data()), bin.size()));
    writeSeed(corpus / "stream_text", c.name, text);
    writeSeed(corpus / "stream_text", std::string(c.name) + "_split",
              "# comment line\r\n" + text.substr(0, text.size() / 2) + "|" +
                  text.substr(text.size() / 2));
  }
}

inline std::string joinSections(const std::vector<std::string>& sections) {
  std::string out;
  for (size_t i = 0; i < sections.size(); ++i) {
    if (i) out += "%%\n";
    out += sections[i];
    if (out.empty() || out.back() != '\n') out += '\n';
  }
  return out;
}

// From the example study (tests/data/example): its files, and manifests rewritten to name the
// a.csv..d.csv files of the manifest target.
inline void writeCsvSeeds(const std::filesystem::path& corpus,
                          const std::filesystem::path& example) {
  namespace fs = std::filesystem;
  const std::string manifest = io::readFile((example / "manifest.csv").string());
  const std::string survey = io::readFile((example / "survey.csv").string());
  const std::string layout = io::readFile((example / "layout.csv").string());
  std::vector<std::string> trials;
  for (const char* t : {"P01-01", "P01-02", "P02-01", "P02-02"})
    trials.push_back(io::readFile((example / "trials" / (std::string(t) + ".csv")).string()));

  writeSeed(corpus / "csv_reader", "manifest", manifest);
  writeSeed(corpus / "csv_reader", "trial", trials[0]);
  writeSeed(corpus / "csv_reader", "quoted_crlf_bom",
            "\xEF\xBB\xBF"
            "a,\"b \"\"q\"\"\",c\r\n1,\"x\r\ny\",3.5e2\r\n-0,+1, 7 \r\n\r\n");
  for (size_t i = 0; i < trials.size(); ++i)
    writeSeed(corpus / "trial_csv", "example_" + std::to_string(i), trials[i]);
  writeSeed(corpus / "trial_csv", "fixture", kFixtureTrial);
  writeSeed(corpus / "trial_csv", "no_accel", "time,a,b\n0,1,2\n0.5,3,4\n1.0,5,6\n");

  std::string m = "trial_id,participant,emotion,gesture,file,session\n";
  const char* names[] = {"a.csv", "b.csv", "c.csv", "d.csv"};
  const char* rows[] = {"P01-01,P01,relaxed,\"STROKE\",", "P01-02,P01,e1,\"SQUEEZE\",",
                        "P02-01,P02,pleased,PAT,", "P02-02,P02,sleepy,hold,"};
  for (int i = 0; i < 4; ++i)
    m += std::string(rows[i]) + names[i] + ",1\n";
  std::vector<std::string> sections = {m, trials[0], trials[1], trials[2], trials[3]};
  writeSeed(corpus / "manifest", "four_trials", joinSections(sections));
  sections.push_back(survey);
  writeSeed(corpus / "manifest", "four_trials_survey", joinSections(sections));
  sections.push_back(layout);
  writeSeed(corpus / "manifest", "four_trials_survey_layout", joinSections(sections));

  writeSeed(corpus / "survey", "example", survey);
  writeSeed(corpus / "survey", "small",
            "participant,emotion,gesture,rating\nP01,e1,STROKE,5\nP01,relaxed,pat,1\n"
            "P02,distressed,SLAP,3\n");
  writeSeed(corpus / "layout", "fixture",
            "channel,region,x,y,z\nhead,head,0,0.12,0.05\nback,back,0,0,0.08\n"
            "left,flank,-0.05,0,0.04\nright,flank,0.05,0,0.04\n");
  writeSeed(corpus / "layout", "no_z",
            "channel,region,x,y\nright,a,1,2\nleft,b,3,4\nback,c,5,6\nhead,d,7,8\n");

  // HDF5: the example study and the fixture, plain and compressed.
  const fs::path tmp = scratchDir() / "seeds";
  fs::create_directories(tmp);
  io::ImportOptions options;
  options.surveyPath = (example / "survey.csv").string();
  options.layoutPath = (example / "layout.csv").string();
  const Study exampleStudy = io::importManifest((example / "manifest.csv").string(), options);
  const Study fixture =
      io::importManifest((writeFixture("seed_fixture") / "manifest.csv").string(), {});
  int n = 0;
  for (const Study* st : {&exampleStudy, &fixture}) {
    for (int level : {0, 1}) {
      const std::string path = (tmp / "seed.h5").string();
      io::saveStudy(*st, path, io::SaveOptions{level});
      writeSeed(corpus / "study_h5", "study_" + std::to_string(n++), io::readFile(path));
    }
  }
}

inline std::string haartRecording(int frames, int seed) {
  std::string text;
  for (int f = 0; f < frames; ++f)
    for (int r = 0; r < 10; ++r) {
      for (int c = 0; c < 10; ++c) {
        if (c) text += ',';
        text += std::to_string(1023 - (r * 7 + c * 3 + f * 13 + seed) % 400);
      }
      text += '\n';
    }
  return text;
}

inline void writeHaartSeeds(const std::filesystem::path& corpus) {
  writeSeed(corpus / "haart_frames", "two_frames", std::string(1, '\0') + haartRecording(2, 0));
  writeSeed(corpus / "haart_frames", "five_frames_max3",
            std::string(1, '\3') + haartRecording(5, 1));
  const std::string manifest =
      "file,participant,substrate,cover,gesture,challenge_split,n_frames\n"
      "r0.csv.gz,P1,none,none,pat,test,3\n"
      "r1.csv.gz,P3,foam,fur,stroke,train,3\n"
      "r2.csv.gz,P10,curve,short,notouch,train,2\n";
  writeSeed(
      corpus / "haart_folder", "three_recordings",
      joinSections({manifest, haartRecording(3, 0), haartRecording(3, 5), haartRecording(2, 9)}));
}

inline void writeLossMatrixSeeds(const std::filesystem::path& corpus) {
  std::string counts, loss = ",e1,e2,e3,e4,e5,e6,e7,e8,e9\n";
  for (int i = 0; i < 9; ++i) {
    loss += "e" + std::to_string(i + 1);
    for (int j = 0; j < 9; ++j) {
      counts += (j ? "," : "") + std::to_string(i == j ? 20 + i : (i + 2 * j) % 5);
      loss += "," + std::to_string(std::abs(i - j) * 0.125);
    }
    counts += "\r\n";
    loss += "\n";
  }
  writeSeed(corpus / "loss_matrix", "confusion_9", std::string(1, char(8)) + counts);
  writeSeed(corpus / "loss_matrix", "loss_9_labelled", std::string(1, char(0x88)) + loss);
  writeSeed(corpus / "loss_matrix", "loss_3_comment",
            std::string(1, char(0x82)) + "# asymmetric\n0,1,2\n0.5,0,1\n3,2,0\n");
}

// Small forests (few trees, few features) and a small live model trained on a tiny simulated
// study. The first byte is the target's flag: 1 = recompute the checksum after mutation.
inline void writeModelSeeds(const std::filesystem::path& corpus) {
  FeatureMatrix x(24, 4);
  std::vector<int> labels(24);
  for (int i = 0; i < 24; ++i) {
    labels[size_t(i)] = i % 3;
    for (int j = 0; j < 4; ++j)
      x(i, j) = float((i * 7 + j * 5) % 11) + float(labels[size_t(i)]);
  }
  struct Case {
    const char* name;
    int trees, maxDepth;
    bool oob;
  };
  for (const Case& c : {Case{"three_trees", 3, 0, false}, Case{"two_trees_oob", 2, 0, true},
                        Case{"stumps", 4, 1, false}}) {
    ForestOptions o;
    o.trees = c.trees;
    o.maxDepth = c.maxDepth;
    o.computeOob = c.oob;
    o.threads = 1;
    Forest f;
    f.train(x, labels, 3, o);
    const std::string bytes = f.serialize();
    writeSeed(corpus / "forest", std::string(c.name) + "_fixsum", "\x01" + bytes);
    writeSeed(corpus / "forest", c.name, std::string(1, '\0') + bytes);
  }

  SimulatorOptions sim;
  sim.participants = 2;
  sim.scale = 0.1;
  sim.sensorCount = 8;
  sim.threads = 1;
  const Study study = simulateStudy(sim);
  LiveTrainOptions train;
  train.forest.trees = 2;
  train.forest.maxDepth = 3;
  train.forest.threads = 1;
  for (bool gesture : {true, false}) {
    train.gesture = gesture;
    const std::string bytes = io::serializeLiveModel(trainLiveModel(study, train));
    const std::string name = gesture ? "emotion_gesture" : "emotion_only";
    writeSeed(corpus / "live_model", name + "_fixsum", "\x01" + bytes);
    writeSeed(corpus / "live_model", name, std::string(1, '\0') + bytes);
  }
  // Version-2 bundles: other learners' fitted state behind the header.
  train.gesture = false;
  train.learner.tune = false;
  for (LearnerKind kind : {LearnerKind::Logistic, LearnerKind::Knn, LearnerKind::Svm}) {
    train.learner.kind = kind;
    const std::string bytes = io::serializeLiveModel(trainLiveModel(study, train));
    const std::string name = std::string(learnerName(kind)) + "_emotion_only";
    writeSeed(corpus / "live_model", name + "_fixsum", "\x01" + bytes);
    writeSeed(corpus / "live_model", name, std::string(1, '\0') + bytes);
  }
}

inline void writeSeedCorpora(const std::filesystem::path& corpus,
                             const std::filesystem::path& example) {
  writeStreamSeeds(corpus);
  writeCsvSeeds(corpus, example);
  writeHaartSeeds(corpus);
  writeLossMatrixSeeds(corpus);
  writeModelSeeds(corpus);
}

}  // namespace ta::fuzz
