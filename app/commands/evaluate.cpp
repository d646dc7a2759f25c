// `touchaffect evaluate --confusion FILE.csv [--loss-matrix L.csv] [--json]`: the expected-loss
// tables and baselines of docs/method.md#losses for an external 9x9 confusion matrix of counts, so
// a published matrix can be analysed without the data.
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/report_text.hpp"
#include "core/error.hpp"
#include "core/evaluation/losses.hpp"
#include "io/loss_matrix_csv.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

struct EvaluateOptions {
  std::string confusion;
  std::string lossMatrix;
  std::string lossKey = "custom";
  bool rawLoss = false;
  bool json = false;
};

void runEvaluate(const EvaluateOptions& o) {
  const std::vector<Emotion> emotions = affectGridEmotions();
  const Eigen::MatrixXd counts = io::readConfusionCsv(o.confusion, int(emotions.size()), emotions);
  std::vector<Loss> losses = gridLosses(emotions);
  if (!o.lossMatrix.empty()) {
    for (const Loss& l : losses)
      if (l.key == o.lossKey)
        throw InputError("--loss-key",
                         "'" + o.lossKey + "' is a built-in loss; choose another name");
    losses.push_back(io::readLossMatrixCsv(
        o.lossMatrix, {int(emotions.size()), !o.rawLoss, o.lossKey}, emotions));
  }
  const ConfusionEvaluation ev = evaluateConfusion(counts, losses, emotions);
  if (o.json)
    std::cout << io::toText(io::confusionEvaluationJson(ev, losses, o.confusion));
  else
    std::cout << renderConfusionEvaluation(ev, o.confusion);
}

CommandRegistration evaluateReg{
    {"evaluate",
     "Expected-loss tables and baselines for a 9x9 confusion matrix (CSV of "
     "counts, rows true e1..e9)",
     [](CLI::App& sub) {
       auto o = std::make_shared<EvaluateOptions>();
       sub.add_option("--confusion", o->confusion,
                      "CSV of counts: 9 rows (true e1..e9) x 9 columns "
                      "(decided); optional header row and label column")
           ->required();
       sub.add_option("--loss-matrix", o->lossMatrix,
                      "an extra 9x9 loss (rows true, columns decided; "
                      "asymmetric allowed), normalised to max 1");
       sub.add_option("--loss-key", o->lossKey, "the name of --loss-matrix in the tables")
           ->capture_default_str();
       sub.add_flag("--raw-loss", o->rawLoss, "do not normalise --loss-matrix to a maximum of 1");
       sub.add_flag("--json", o->json, "JSON (schema: docs/report.md) instead of text");
       sub.callback([o] { runEvaluate(*o); });
     },
     60}};

}  // namespace
}  // namespace ta::app
