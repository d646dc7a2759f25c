// `touchaffect record`: run a study protocol for one participant and record it from a live input
// (docs/recording.md); `touchaffect protocol`: check a protocol file and print it in full.
#include <atomic>
#include <iostream>
#include <map>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/stop_signals.hpp"
#include "app/record/recorder.hpp"
#include "core/live/recognizer.hpp"
#include "io/atomic_file.hpp"
#include "io/protocol_file.hpp"
#include "io/stream_transport.hpp"

namespace ta::app {
namespace {

constexpr double kMaxStallSeconds = 3600;

void runRecord(RecordOptions o) {
  if (o.boundaries == RecordOptions::Boundaries::Key && o.autoAdvance)
    throw CLI::ValidationError("--boundaries key",
                               "needs someone to press the key: not with --auto");
  // The terminal answers too, unless --auto or the frames themselves come on stdin.
  o.terminal =
      !o.autoAdvance && io::StreamAddress::parse(o.input).kind != io::StreamAddress::Kind::Stdio;
  checkOutputFile(o.output, "-o", {o.protocolPath});
  std::atomic<bool> stop{false};
  RecordResult r;
  {
    const StopOnSignals signals(stop);  // Ctrl-C: fold the journal into the study, then exit
    r = runRecording(o, stop);
  }
  std::cout << "participant " << o.participant << ": " << r.trialsRecorded << " trials recorded, "
            << r.trialsInStudy << " in " << o.output
            << (r.protocolDone ? ", protocol done" : ", stopped (resume with --resume)") << "\n";
}

CommandRegistration recordReg{
    {"record", "Run a study protocol and record a participant from a live sensor input",
     [](CLI::App& sub) {
       auto o = std::make_shared<RecordOptions>();
       sub.add_option("--protocol", o->protocolPath,
                      "Protocol file (JSON, docs/recording.md); default: the study's own, or the "
                      "paper's for a new study");
       sub.add_option("--participant", o->participant, "Participant id, e.g. P01")->required();
       sub.add_option("--input", o->input,
                      "serial://DEVICE?baud=N, osc.udp://HOST:PORT, udp://, tcp:// or stdio")
           ->required();
       sub.add_option("-o,--output", o->output, "Study file (.h5), created or added to")
           ->required();
       sub.add_flag("--resume", o->resume, "Continue this participant's protocol where it stopped");
       sub.add_flag("--auto", o->autoAdvance,
                    "Unattended: no keyboard; prompts advance by themselves, surveys are "
                    "answered on the prompt channel");
       auto boundaries = std::make_shared<std::string>("segmenter");
       sub.add_option("--boundaries", *boundaries,
                      "What starts and ends a trial: segmenter (the touch's onset and offset) or "
                      "key (Enter on the terminal, pressed twice; a foot switch)")
           ->check(CLI::IsMember({"segmenter", "key"}))
           ->capture_default_str();
       sub.add_option("--prompts", o->prompts,
                      "Announce each prompt as a JSON line to udp://HOST:PORT");
       sub.add_option("--stall", o->stallSeconds, "No frames this long: input stopped (s)")
           ->transform(numberIn(0.05, kMaxStallSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--offset", o->segmenter.offsetSeconds, "Quiet time (s) that ends a touch")
           ->transform(numberIn(LiveLimits::minOffsetSeconds, LiveLimits::maxOffsetSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--pressure-threshold", o->segmenter.pressureThreshold,
                      "Readings above baseline that start a touch")
           ->transform(numberIn(LiveLimits::minThreshold, LiveLimits::maxPressureThreshold))
           ->capture_default_str();
       sub.add_option("--accel-threshold", o->segmenter.accelThreshold,
                      "Motion in g that starts a touch")
           ->transform(numberIn(LiveLimits::minThreshold, LiveLimits::maxAccelThreshold, "g"))
           ->capture_default_str();
       sub.add_flag("--quiet", o->quiet, "No progress lines on stderr");
       sub.callback([o, boundaries] {
         o->boundaries = *boundaries == "key" ? RecordOptions::Boundaries::Key
                                              : RecordOptions::Boundaries::Segmenter;
         runRecord(*o);
       });
     },
     62}};

struct ProtocolArgs {
  std::string file;
  std::string output;
};

CommandRegistration protocolReg{
    {"protocol", "Check a recording protocol file and print it in full (default: the paper's)",
     [](CLI::App& sub) {
       auto a = std::make_shared<ProtocolArgs>();
       sub.add_option("file", a->file, "Protocol file (JSON); none = the paper's protocol");
       sub.add_option("-o,--output", a->output, "Write the full protocol JSON here");
       sub.callback([a] {
         checkOutputFile(a->output, "-o", {a->file});
         const Protocol p = a->file.empty() ? io::paperProtocol() : io::loadProtocol(a->file);
         const std::string text = io::protocolToJson(p);
         if (!a->output.empty())
           io::writeFileAtomically(a->output, text);
         else
           std::cout << text;
         std::cerr << "protocol '" << p.name << "': " << p.emotions.size() << " emotions, "
                   << p.gestures.size() << " gestures (" << p.performedGestures().size()
                   << " performed), " << p.repetitions << " repetition(s), " << p.sensors.channels
                   << " pressure channels" << (p.sensors.accelerometer ? " + accelerometer" : "")
                   << " at " << p.sensors.sampleRate << " Hz\n";
       });
     },
     63}};

}  // namespace
}  // namespace ta::app
