// `cartomatic objects-train`: renders the object classifier's training data
// with the simulator (robot/perception/object_training.h), trains the model
// (OpenCV ml, robot/perception/object_classifier.h) and writes it; prints the
// confusion matrix on unseen instances (a third stream of instances) against
// the nearest-colour-and-size baseline. Reproducible from --seed. The build
// runs it once to make the model the robots load (docs/objects.md).
#include <chrono>
#include <cstdio>
#include <string>

#include "robot/apps/commands.h"
#include "robot/perception/object_classifier.h"
#include "robot/perception/object_training.h"
#include "shared/io/file_util.h"

namespace cartomatic::apps {
namespace {

struct ObjectsTrainFlags {
  uint64_t seed = 1;
  std::string out;
  bool report = false;
  std::string classifier = "svm";
  int instances = 20;
  int views = 5;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Evaluation {
  perception::ConfusionMatrix model, baseline;
};

Evaluation Evaluate(const perception::ObjectClassifier& c,
                    const perception::NearestColourSizeBaseline& b,
                    const std::vector<perception::LabelledFeatures>& test) {
  Evaluation e;
  for (const perception::LabelledFeatures& s : test) {
    e.model.Add(s.label, c.Predict(s.features));
    e.baseline.Add(s.label, b.Predict(s.features));
  }
  return e;
}

int RunObjectsTrain(const ObjectsTrainFlags& f) {
  Result<perception::ClassifierKind> kind = perception::ParseClassifierKind(f.classifier);
  if (!kind.ok()) return ReportError(kind.status().WithContext("--classifier"));
  perception::ObjectTrainingOptions o;
  o.seed = f.seed;
  o.instances_per_class = f.instances;
  o.views_per_instance = f.views;
  const auto t0 = std::chrono::steady_clock::now();
  std::array<std::vector<perception::LabelledFeatures>, 3> sets;
  for (int stream = 0; stream < 3; ++stream) {
    Result<std::vector<perception::ObjectSample>> s = perception::GenerateObjectSamples(o, stream);
    if (!s.ok()) return ReportError(s.status());
    sets[static_cast<size_t>(stream)] = perception::Labelled(*s);
  }
  const double generate_s = Seconds(t0);
  std::printf("objects-train: seed %llu, %d instances per class and stream, %d views each\n",
              static_cast<unsigned long long>(f.seed), f.instances, f.views);
  std::printf(
      "samples: train %zu, calibration %zu, test (unseen instances) %zu; rendered in %.1f s\n",
      sets[0].size(), sets[1].size(), sets[2].size(), generate_s);
  Result<perception::NearestColourSizeBaseline> baseline =
      perception::NearestColourSizeBaseline::Train(sets[0]);
  if (!baseline.ok()) return ReportError(baseline.status());

  std::vector<perception::ClassifierKind> kinds = {*kind};
  if (f.report) {
    for (const perception::ClassifierKind k :
         {perception::ClassifierKind::kSvmRbf, perception::ClassifierKind::kMlp,
          perception::ClassifierKind::kRandomTrees}) {
      if (k != *kind) kinds.push_back(k);
    }
  }
  std::string chosen_text;
  for (const perception::ClassifierKind k : kinds) {
    perception::ObjectClassifierOptions co;
    co.kind = k;
    const auto t1 = std::chrono::steady_clock::now();
    Result<perception::ObjectClassifier> c =
        perception::ObjectClassifier::Train(sets[0], sets[1], co);
    if (!c.ok()) return ReportError(c.status());
    const double train_s = Seconds(t1);
    const Evaluation e = Evaluate(*c, *baseline, sets[2]);
    std::printf("\n%s: accuracy %.3f (objects only %.3f), trained in %.2f s\n",
                std::string(perception::ClassifierKindName(k)).c_str(), e.model.Accuracy(),
                e.model.ObjectAccuracy(), train_s);
    if (k == *kind) {
      std::printf("%s", e.model.ToString().c_str());
      std::printf("\nbaseline (nearest colour and size): accuracy %.3f (objects only %.3f)\n%s",
                  e.baseline.Accuracy(), e.baseline.ObjectAccuracy(),
                  e.baseline.ToString().c_str());
      chosen_text = c->Serialize();
    }
  }
  if (!f.out.empty()) {
    if (Status s = io::WriteFileAtomically(f.out, chosen_text); !s.ok()) return ReportError(s);
    std::printf("\nwrote %s (%zu bytes); total %.1f s\n", f.out.c_str(), chosen_text.size(),
                Seconds(t0));
  }
  return 0;
}

}  // namespace

void AddObjectsTrainCommand(CLI::App& app, CommandRunner& runner) {
  auto flags = std::make_shared<ObjectsTrainFlags>();
  CLI::App* cmd = app.add_subcommand(
      "objects-train",
      "Render the object classifier's training data with the simulator, train it (OpenCV ml) "
      "and print the confusion matrix on unseen instances against a baseline");
  cmd->add_option("--seed", flags->seed, "Seed of the instances, scenes and views")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Write the model (YAML) here");
  cmd->add_flag("--report", flags->report, "Also train and compare the other classifiers");
  cmd->add_option("--classifier", flags->classifier, "svm, mlp or trees")->capture_default_str();
  cmd->add_option("--instances", flags->instances, "Instances per class and stream")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--views", flags->views, "Views per instance")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->callback([flags, &runner] { runner.Set([flags] { return RunObjectsTrain(*flags); }); });
}

}  // namespace cartomatic::apps
