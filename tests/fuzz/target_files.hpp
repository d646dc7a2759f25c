#pragma once
// Fuzz targets for the binary and foreign study files: the HDF5 study (io/study_h5.hpp), HAART
// folders and recordings (io/haart.hpp), and loss / confusion matrix CSVs (io/loss_matrix_csv.hpp).
#include <zlib.h>

#include <cmath>
#include <string>
#include <string_view>

#include "io/haart.hpp"
#include "io/loss_matrix_csv.hpp"
#include "io/study_h5.hpp"
#include "tests/fuzz/common.hpp"
#include "tests/fuzz/target_csv.hpp"

namespace ta::fuzz {

inline void fuzzStudyH5(std::string_view data) {
  const std::string path = writeScratch("study.h5", data);
  checkStudy(io::loadStudy(path));
}

// One recording's text, in memory. The first byte picks maxFrames (0 = all).
inline void fuzzHaartFrames(std::string_view data) {
  if (data.empty()) return;
  const int maxFrames = uint8_t(data[0]) % 8;
  data.remove_prefix(1);
  const SignalMatrix m = io::parseHaartFrames(data, "fuzz.csv", maxFrames);
  TA_FUZZ_CHECK(m.cols() == io::kHaartGridSize * io::kHaartGridSize);
  if (maxFrames > 0) TA_FUZZ_CHECK(m.rows() <= maxFrames);
  TA_FUZZ_CHECK(m.allFinite() && (m.size() == 0 || (m.minCoeff() >= 0 && m.maxCoeff() <= 1023)));
}

// A HAART folder: sections manifest.csv, then recordings r0.csv.gz..r3.csv.gz. A section that
// already starts with the gzip magic is written as is (corrupt gzip streams); the others are
// compressed here, so the fuzzer explores the CSV inside rather than zlib's error paths.
inline void fuzzHaartFolder(std::string_view data) {
  const auto sections = splitSections(data, 5);
  const auto dir = freshDir("haart");
  writeIn(dir, "manifest.csv", sections[0]);
  for (size_t i = 1; i < sections.size(); ++i) {
    const std::string name = "r" + std::to_string(i - 1) + ".csv.gz";
    const std::string_view s = sections[i];
    if (s.size() >= 2 && uint8_t(s[0]) == 0x1f && uint8_t(s[1]) == 0x8b) {
      writeIn(dir, name, s);
    } else {
      gzFile gz = gzopen((dir / name).c_str(), "wb1");
      if (!gz) return;
      if (!s.empty()) gzwrite(gz, s.data(), unsigned(s.size()));
      gzclose(gz);
    }
  }
  io::HaartOptions options;
  options.threads = 1;
  options.maxFrames = sections[0].size() % 3 == 0 ? 0 : 4;
  TA_FUZZ_CHECK(io::isHaartFolder(dir.string()) || true);  // must not throw either way
  const Study study = io::loadHaart(dir.string(), options);
  checkStudy(study);
  TA_FUZZ_CHECK(study.layout.channelCount() == 100 && study.layout.isGrid());
}

// The first byte picks the expected size (1..12) and the kind of matrix.
inline void fuzzLossMatrix(std::string_view data) {
  if (data.empty()) return;
  const int size = 1 + uint8_t(data[0]) % 12;
  const bool asLoss = uint8_t(data[0]) & 0x80;
  data.remove_prefix(1);
  io::MatrixCsvOptions options;
  options.size = size;
  const Eigen::MatrixXd m = io::parseMatrixCsv("fuzz.csv", std::string(data), options);
  TA_FUZZ_CHECK(m.rows() == size && m.cols() == size);
  TA_FUZZ_CHECK(m.allFinite() && m.minCoeff() >= 0);
  const std::string path = writeScratch("matrix.csv", data);
  if (asLoss) {
    io::LossCsvOptions lossOptions;
    lossOptions.size = size;
    const Loss loss = io::readLossMatrixCsv(path, lossOptions);
    TA_FUZZ_CHECK(loss.matrix.rows() == size && loss.matrix.allFinite());
    TA_FUZZ_CHECK(loss.matrix.minCoeff() >= 0 && std::abs(loss.matrix.maxCoeff() - 1.0) < 1e-9);
  } else {
    const Eigen::MatrixXd c = io::readConfusionCsv(path, size);
    TA_FUZZ_CHECK(c.rows() == size && c.cols() == size && c.allFinite());
  }
}

}  // namespace ta::fuzz
