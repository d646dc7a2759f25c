#include "app/gui/figure_export.hpp"

#include <cctype>
#include <filesystem>

#include "io/atomic_file.hpp"
#include "views/figures.hpp"

namespace ta::app {

bool isFigureFrame(const std::string& name) {
  return name.rfind(kFigurePrefix, 0) == 0;
}

std::string figureOfFrame(const std::string& name) {
  return isFigureFrame(name) ? name.substr(std::string(kFigurePrefix).size()) : name;
}

std::vector<std::string> figureFrames(const std::vector<std::string>& views,
                                      const Analysis* analysis, std::vector<std::string>* skipped) {
  std::vector<std::string> frames;
  for (const views::FigureSpec& f : views::figureSpecs()) {
    if (!views.empty() && std::find(views.begin(), views.end(), f.view) == views.end() &&
        std::find(views.begin(), views.end(), "dashboard") == views.end())
      continue;
    const std::string why =
        analysis ? views::figureUnavailable(f.name, *analysis) : std::string("no analysis");
    if (why.empty())
      frames.push_back(kFigurePrefix + f.name);
    else if (skipped)
      skipped->push_back(f.name + ": " + why);
  }
  return frames;
}

std::string figureStem(const std::string& figure, const std::string& participant) {
  if (participant.empty()) return figure;
  std::string stem = figure + "_";
  for (const char c : participant)
    stem += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return stem;
}

std::vector<std::string> writeFigureFiles(const std::string& dir, const FigureFiles& files) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::filesystem::path base = std::filesystem::path(dir) / files.name;
  if (!files.svg.empty()) out.emplace_back(base.string() + ".svg", files.svg);
  out.emplace_back(base.string() + ".csv", files.csv);
  io::writeFilesAtomically(out);
  std::vector<std::string> paths;
  for (const auto& f : out)
    paths.push_back(f.first);
  return paths;
}

}  // namespace ta::app
