// `touchaffect trim STUDY.h5 TRIAL --first N --last M | --undo` and
// `touchaffect annotate STUDY.h5 TRIAL TEXT`: edit a study's trial after it was recorded
// (docs/formats.md#trims). A trim keeps frames N..M for every command; the frames outside stay in
// the file, and --undo brings them back. Both rewrite the study atomically.
#include <iostream>
#include <memory>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "core/study_edit.hpp"
#include "io/study_edit_file.hpp"

namespace ta::app {
namespace {

constexpr int64_t kMaxFrame = int64_t(1) << 40;

struct TrimArgs {
  std::string study, trial;
  int64_t first = -1, last = -1;
  bool undo = false;
};

void printTrial(const Trial& t) {
  std::cout << t.id << ": frames " << trimFirst(t) << ".." << trimFirst(t) + t.samples() - 1
            << " of " << recordedSamples(t) << " recorded"
            << (isTrimmed(t) ? " (trimmed)" : " (whole)")
            << (t.note.empty() ? "" : "; note: " + t.note) << "\n";
}

void runTrim(const TrimArgs& a) {
  io::TrialEdit e;
  if (a.undo) {
    e.untrim = true;
  } else {
    if (a.first < 0 || a.last < 0) throw CLI::ValidationError("--first/--last", "both, or --undo");
    e.trim = true;
    e.first = a.first;
    e.end = a.last + 1;
  }
  printTrial(io::editStudyFile(a.study, a.trial, e));
}

CommandRegistration trimReg{
    {"trim", "Keep frames FIRST..LAST of a recorded trial for every command (reversible)",
     [](CLI::App& sub) {
       auto a = std::make_shared<TrimArgs>();
       sub.add_option("study", a->study, "Study file (.h5)")->required();
       sub.add_option("trial", a->trial, "Trial id")->required();
       auto* first =
           sub.add_option("--first", a->first,
                          "First frame kept, counted from the trial's first recorded frame")
               ->transform(integerIn(0, kMaxFrame));
       auto* last =
           sub.add_option("--last", a->last, "Last frame kept")->transform(integerIn(0, kMaxFrame));
       sub.add_flag("--undo", a->undo, "Keep the whole trial as recorded again")
           ->excludes(first)
           ->excludes(last);
       sub.callback([a] { runTrim(*a); });
     },
     64}};

struct AnnotateArgs {
  std::string study, trial, text;
};

CommandRegistration annotateReg{
    {"annotate", "Set a recorded trial's note (free text; empty clears it)",
     [](CLI::App& sub) {
       auto a = std::make_shared<AnnotateArgs>();
       sub.add_option("study", a->study, "Study file (.h5)")->required();
       sub.add_option("trial", a->trial, "Trial id")->required();
       sub.add_option("text", a->text, "The note")->required();
       sub.callback([a] {
         io::TrialEdit e;
         e.setNote = true;
         e.note = a->text;
         printTrial(io::editStudyFile(a->study, a->trial, e));
       });
     },
     65}};

}  // namespace
}  // namespace ta::app
