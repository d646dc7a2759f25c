// The native HDF5 study file: exact round trips, and one test per kind of damaged or foreign file,
// each checking that the message names the file, the HDF5 path and what was expected.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/error.hpp"
#include "io/csv_import.hpp"
#include "io/open_study.hpp"
#include "io/study_h5.hpp"

namespace ta::io {
namespace {
namespace fs = std::filesystem;

#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

void expectSameStudy(const Study& a, const Study& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.nominalSampleRate, b.nominalSampleRate);
  ASSERT_EQ(a.layout.channelCount(), b.layout.channelCount());
  for (int c = 0; c < a.layout.channelCount(); ++c) {
    EXPECT_EQ(a.layout.pressure[c].name, b.layout.pressure[c].name);
    EXPECT_EQ(a.layout.pressure[c].region, b.layout.pressure[c].region);
    EXPECT_EQ(a.layout.pressure[c].position, b.layout.pressure[c].position);
  }
  EXPECT_EQ(a.layout.hasAccelerometer, b.layout.hasAccelerometer);
  EXPECT_EQ(a.layout.gridRows, b.layout.gridRows);
  EXPECT_EQ(a.layout.gridCols, b.layout.gridCols);
  EXPECT_EQ(a.layout.pressureFullScale, b.layout.pressureFullScale);
  ASSERT_EQ(a.emotions.size(), b.emotions.size());
  for (size_t e = 0; e < a.emotions.size(); ++e) {
    EXPECT_EQ(a.emotions[e].name, b.emotions[e].name);
    EXPECT_EQ(a.emotions[e].code, b.emotions[e].code);
    EXPECT_EQ(a.emotions[e].valence, b.emotions[e].valence);
    EXPECT_EQ(a.emotions[e].arousal, b.emotions[e].arousal);
  }
  EXPECT_EQ(a.emotionsOnAffectGrid, b.emotionsOnAffectGrid);
  EXPECT_EQ(a.gestures, b.gestures);
  EXPECT_EQ(a.participants, b.participants);
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (size_t i = 0; i < a.trials.size(); ++i) {
    const Trial &x = a.trials[i], &y = b.trials[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.participant, y.participant);
    EXPECT_EQ(x.emotion, y.emotion);
    EXPECT_EQ(x.gesture, y.gesture);
    EXPECT_EQ(x.sampleRate, y.sampleRate);
    EXPECT_EQ(x.conditions, y.conditions);
    ASSERT_EQ(x.pressure.rows(), y.pressure.rows());
    ASSERT_EQ(x.pressure.cols(), y.pressure.cols());
    EXPECT_TRUE((x.pressure.array() == y.pressure.array()).all()) << "trial " << i;
    ASSERT_EQ(x.accel.rows(), y.accel.rows());
    ASSERT_EQ(x.accel.cols(), y.accel.cols());
    EXPECT_TRUE((x.accel.array() == y.accel.array()).all()) << "trial " << i;
  }
  EXPECT_EQ(a.survey.gestures, b.survey.gestures);
  EXPECT_EQ(a.survey.participants, b.survey.participants);
  EXPECT_EQ(a.survey.emotions, b.survey.emotions);
  EXPECT_EQ(a.survey.ratings, b.survey.ratings);
}

// A random study exercising every field: grid layout, unlabelled trials, odd strings, conditions
// present on some trials only, per-trial rates, extreme float values.
Study randomStudy(bool accel, bool survey) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-1000, 1000);
  Study s;
  s.name = "random \xC3\xA9tude";  // UTF-8
  s.description = "seeded, with \"quotes\" and a\nnewline";
  s.layout.gridRows = 2;
  s.layout.gridCols = 3;
  for (int c = 0; c < 6; ++c)
    s.layout.pressure.push_back({"r" + std::to_string(c / 3) + "c" + std::to_string(c % 3), "grid",
                                 Eigen::Vector3f(0.1f * c, -0.2f * c, 1e-7f * c)});
  s.layout.hasAccelerometer = accel;
  s.layout.pressureFullScale = 4095.0f;
  s.emotions = {{"calm", "c", 1, -1}, {"tense", "t", -1, 1}};
  s.gestures = {"wave", "", "STROKE"};
  s.participants = {"A", "B", "C"};
  s.nominalSampleRate = 54.321;
  for (int i = 0; i < 17; ++i) {
    Trial t;
    t.id = "trial/" + std::to_string(i);
    t.participant = i % 3;
    t.emotion = i % 4 == 0 ? -1 : i % 2;
    t.gesture = i % 5 == 0 ? -1 : i % 3;
    t.sampleRate = 54.321 + i * 1e-9;
    const int T = 1 + (i * 37) % 300;
    t.pressure.resize(T, 6);
    for (Eigen::Index k = 0; k < t.pressure.size(); ++k)
      t.pressure.data()[k] = u(rng);
    t.pressure(0, 0) = ta::kMaxSampleMagnitude;  // the largest sample a study may hold
    t.pressure(T - 1, 5) = std::numeric_limits<float>::denorm_min();
    if (accel) {
      t.accel.resize(T, 3);
      for (Eigen::Index k = 0; k < t.accel.size(); ++k)
        t.accel.data()[k] = u(rng) * 1e-3f;
    } else {
      t.accel.resize(0, 3);
    }
    if (i % 2) t.conditions["cover"] = i % 4 == 1 ? "fur" : "";
    if (i % 3 == 0) t.conditions["substrate, kind"] = "foam";
    s.trials.push_back(std::move(t));
  }
  if (survey) {
    s.survey.resize(3, 2, {"wave", "", "STROKE", "SLAP"});
    for (size_t k = 0; k < s.survey.ratings.size(); ++k)
      s.survey.ratings[k] = uint8_t(k % 6);
  }
  return s;
}

class StudyH5 : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_h5_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = (dir_ / "study.h5").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string loadError(const std::string& path) {
    try {
      loadStudy(path);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an InputError";
    return "";
  }

  // Opens the saved file for surgery with the HDF5 C API.
  template <class Fn>
  void edit(Fn&& fn) {
    const hid_t f = H5Fopen(file_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    fn(f);
    H5Fclose(f);
  }
  static void replaceInt64(hid_t f, const char* name, const std::vector<int64_t>& v) {
    H5Ldelete(f, name, H5P_DEFAULT);
    const hsize_t n = v.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d =
        H5Dcreate2(f, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Sclose(space);
  }
  static void setVersion(hid_t f, int32_t v) {
    H5Adelete(f, "version");
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(f, "version", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
    H5Sclose(space);
  }

  fs::path dir_;
  std::string file_;
};

TEST_F(StudyH5, RoundTripsEveryFieldExactly) {
  for (bool accel : {true, false})
    for (bool survey : {true, false}) {
      SCOPED_TRACE(testing::Message() << "accel " << accel << " survey " << survey);
      const Study s = randomStudy(accel, survey);
      saveStudy(s, file_);
      expectSameStudy(s, loadStudy(file_));
    }
}

TEST_F(StudyH5, RoundTripsCompressed) {
  const Study s = randomStudy(true, true);
  saveStudy(s, file_, SaveOptions{6});
  expectSameStudy(s, loadStudy(file_));
}

TEST_F(StudyH5, ExampleStudyImportSaveLoad) {
  const Study imported = openStudy(std::string(TOUCHAFFECT_SOURCE_DIR) + "/tests/data/example");
  saveStudy(imported, file_);
  const Study loaded = openStudy(file_);
  expectSameStudy(imported, loaded);
  // Saving again gives a study that loads identically (the file is a fixed point).
  const std::string again = (dir_ / "again.h5").string();
  saveStudy(loaded, again);
  expectSameStudy(loaded, loadStudy(again));
  // A study file under another extension is still recognised by its signature.
  const std::string renamed = (dir_ / "study.dat").string();
  fs::copy_file(file_, renamed);
  EXPECT_EQ(openStudy(renamed).trials.size(), imported.trials.size());
}

TEST_F(StudyH5, EmptyStudyRoundTrips) {
  Study s;
  s.layout.pressure = {{"only", "", Eigen::Vector3f::Zero()}};
  saveStudy(s, file_);
  expectSameStudy(s, loadStudy(file_));
}

TEST_F(StudyH5, SaveReplacesAtomicallyAndLeavesNoTemporaries) {
  saveStudy(randomStudy(true, false), file_);
  Study bad = randomStudy(true, false);
  bad.trials[3].pressure(0, 0) = std::numeric_limits<float>::quiet_NaN();
  const auto before = fs::file_size(file_);
  EXPECT_THROW(saveStudy(bad, file_), InputError);  // refused before anything is written
  EXPECT_EQ(fs::file_size(file_), before);
  // A directory in the way of the target: the save fails, nothing is left behind.
  const std::string blocked = (dir_ / "blocked.h5").string();
  fs::create_directories(fs::path(blocked) / "inside");
  EXPECT_ANY_THROW(saveStudy(randomStudy(true, false), blocked));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 2);
  EXPECT_NO_THROW(loadStudy(file_));
}

// ---- one test per kind of bad file ----

TEST_F(StudyH5, MissingFile) {
  EXPECT_HAS(loadError(file_), "study.h5: no such file");
}

TEST_F(StudyH5, NonHdf5File) {
  std::ofstream(file_) << "trial_id,participant\n";
  const std::string m = loadError(file_);
  EXPECT_HAS(m, file_);
  EXPECT_HAS(m, "not an HDF5 file; expected a TouchAffect study file");
}

TEST_F(StudyH5, TruncatedFile) {
  saveStudy(randomStudy(true, true), file_);
  const auto size = fs::file_size(file_);
  for (auto keep : {size / 2, size - 1, uintmax_t(600)}) {
    fs::resize_file(file_, keep);
    const std::string m = loadError(file_);
    EXPECT_HAS(m, file_);
    EXPECT_HAS(m, "truncated");
    saveStudy(randomStudy(true, true), file_);
  }
}

TEST_F(StudyH5, ForeignHdf5File) {
  const hid_t f = H5Fcreate(file_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t n = 4;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d =
      H5Dcreate2(f, "data", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const double v[4] = {1, 2, 3, 4};
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
  const std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/");
  EXPECT_HAS(m, "no 'format' attribute: not a TouchAffect study file");
}

TEST_F(StudyH5, WrongFormatName) {
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Adelete(f, "format");
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 5);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(f, "format", type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, "other");
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
  });
  EXPECT_HAS(loadError(file_), "format is 'other', expected 'touchaffect-study'");
}

TEST_F(StudyH5, SchemaVersionFromTheFuture) {
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) { setVersion(f, kStudyFormatVersion + 1); });
  const std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/");
  EXPECT_HAS(m, "schema version 2 is newer than this TouchAffect reads (version 1)");
  edit([](hid_t f) { setVersion(f, 0); });
  EXPECT_HAS(loadError(file_), "schema version 0 is invalid");
}

TEST_F(StudyH5, OffsetBeyondTheDataset) {
  const Study s = randomStudy(true, false);
  saveStudy(s, file_);
  std::vector<int64_t> offsets;
  int64_t rows = 0;
  for (const Trial& t : s.trials) {
    offsets.push_back(rows);
    rows += t.samples();
  }
  offsets[5] = rows - 1;  // runs past the end
  edit([&](hid_t f) { replaceInt64(f, "/trials/offset", offsets); });
  std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/trials/offset[5]");
  EXPECT_HAS(m, "beyond the " + std::to_string(rows) + " rows of /trials/pressure");
  offsets[5] = -3;
  edit([&](hid_t f) { replaceInt64(f, "/trials/offset", offsets); });
  EXPECT_HAS(loadError(file_), ":/trials/offset[5]");
}

TEST_F(StudyH5, CountsThatDoNotMatch) {
  saveStudy(randomStudy(true, false), file_);
  edit([](hid_t f) { replaceInt64(f, "/trials/length", {1, 2, 3}); });
  std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/trials/length");
  EXPECT_HAS(m, "shape 3, expected 17");
  // Pressure columns that do not match the layout's channels.
  saveStudy(randomStudy(true, false), file_);
  edit([](hid_t f) { H5Ldelete(f, "/layout/regions", H5P_DEFAULT); });
  EXPECT_HAS(loadError(file_), ":/layout/regions: missing dataset");
  saveStudy(randomStudy(true, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/trials/accel", H5P_DEFAULT);
    const hsize_t dims[2] = {10, 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t d = H5Dcreate2(f, "/trials/accel", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(space);
  });
  m = loadError(file_);
  EXPECT_HAS(m, ":/trials/accel: shape 10 x 3, expected");
  // A label index out of range is caught by the study validation, naming the trial.
  saveStudy(randomStudy(true, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/trials/participant", H5P_DEFAULT);
    const hsize_t n = 17;
    std::vector<int32_t> v(17, 7);
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d = H5Dcreate2(f, "/trials/participant", H5T_STD_I32LE, space, H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Sclose(space);
  });
  EXPECT_HAS(loadError(file_), "participant index out of range");
}

TEST_F(StudyH5, SizesTooLargeToAllocate) {
  // A chunked dataset may declare any extent without storing it: a damaged or hostile header.
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/trials/pressure", H5P_DEFAULT);
    const hsize_t dims[2] = {hsize_t(1) << 40, 6}, chunk[2] = {1024, 6};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    const hid_t d =
        H5Dcreate2(f, "/trials/pressure", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
    // Every trial claims half of it.
    std::vector<int64_t> offset(17, 0), length(17, int64_t(1) << 39);
    replaceInt64(f, "/trials/offset", offset);
    replaceInt64(f, "/trials/length", length);
  });
  const std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/trials/length");
  EXPECT_HAS(m, "more than this machine's memory");
  // The same for an index array declaring 2^50 trials.
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/trials/offset", H5P_DEFAULT);
    const hsize_t n = hsize_t(1) << 50, chunk = 1024;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, &chunk);
    const hid_t d =
        H5Dcreate2(f, "/trials/offset", H5T_STD_I64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
  });
  EXPECT_HAS(loadError(file_), ":/trials/offset: declares 1125899906842624 elements");
  // And a string dataset declaring 2^26 names in a file of a few KB (found by the fuzzer: the
  // vector of strings alone would take 2 GB).
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/participants", H5P_DEFAULT);
    const hsize_t n = hsize_t(1) << 26, chunk = 1024;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, &chunk);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 4);
    const hid_t d = H5Dcreate2(f, "/participants", type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Dclose(d);
    H5Tclose(type);
    H5Pclose(dcpl);
    H5Sclose(space);
  });
  const std::string names = loadError(file_);
  EXPECT_HAS(names, ":/participants: declares 67108864 elements, more than the file's");
}

TEST_F(StudyH5, WrongElementType) {
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/participants", H5P_DEFAULT);
    const hsize_t n = 3;
    const int32_t v[3] = {1, 2, 3};
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d =
        H5Dcreate2(f, "/participants", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
    H5Sclose(space);
  });
  EXPECT_HAS(loadError(file_), ":/participants: wrong element type; expected strings");
}

TEST_F(StudyH5, ImplausibleElementSizesAreRejectedBeforeReading) {
  // libhdf5 allocates by the file's element size (the fuzzer found a 1.5 GB "float32"): numbers
  // wider than 16 bytes are refused before any read.
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/layout/positions", H5P_DEFAULT);
    const hid_t wide = H5Tcopy(H5T_IEEE_F32LE);
    ASSERT_GE(H5Tset_size(wide, 32), 0);  // still 32 bits of precision, 32 bytes per element
    const hsize_t dims[2] = {6, 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t d =
        H5Dcreate2(f, "/layout/positions", wide, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Sclose(space);
    H5Tclose(wide);
  });
  const std::string m = loadError(file_);
  EXPECT_HAS(m,
             file_ + ":/layout/positions: elements of 32 bytes; expected a number of at most 16");
}

TEST_F(StudyH5, ReadsFixedLengthStringsFromOtherTools) {
  // numpy 'S' arrays and MATLAB write fixed-length strings; accept them.
  saveStudy(randomStudy(false, false), file_);
  edit([](hid_t f) {
    H5Ldelete(f, "/participants", H5P_DEFAULT);
    const hsize_t n = 3;
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 4);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const char data[12] = {'A', 0, 0, 0, 'B', 'x', 0, 0, 'C', 'y', 'z', 'w'};
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d =
        H5Dcreate2(f, "/participants", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(d);
    H5Sclose(space);
    H5Tclose(type);
  });
  EXPECT_EQ(loadStudy(file_).participants, (std::vector<std::string>{"A", "Bx", "Cyzw"}));
}

// ---- variable-length strings (h5py's default, and this writer's before fixed-length) ----

const char* const kStringDatasets[] = {"/layout/channel_names",
                                       "/layout/regions",
                                       "/vocab/emotions/names",
                                       "/vocab/emotions/codes",
                                       "/vocab/gestures",
                                       "/participants",
                                       "/trials/id",
                                       "/trials/condition_names",
                                       "/trials/condition_values",
                                       "/survey/gestures"};
const char* const kStringAttributes[] = {"format", "name", "description", "created_by"};

bool isVariableLength(hid_t typed, bool attribute) {
  const hid_t t = attribute ? H5Aget_type(typed) : H5Dget_type(typed);
  const bool vl = H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0;
  H5Tclose(t);
  return vl;
}

// Fixed-length strings of an attribute or dataset (as this writer stores them).
std::vector<std::string> readFixed(hid_t typed, bool attribute, size_t n) {
  const hid_t fileType = attribute ? H5Aget_type(typed) : H5Dget_type(typed);
  const size_t width = H5Tget_size(fileType);
  const hid_t mem = H5Tcopy(H5T_C_S1);
  H5Tset_size(mem, width);
  H5Tset_cset(mem, H5Tget_cset(fileType));
  H5Tclose(fileType);
  H5Tset_strpad(mem, H5T_STR_NULLPAD);
  std::vector<char> buf(n * width);
  EXPECT_GE(attribute ? H5Aread(typed, mem, buf.data())
                      : H5Dread(typed, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
            0);
  H5Tclose(mem);
  std::vector<std::string> out;
  for (size_t i = 0; i < n; ++i)
    out.emplace_back(buf.data() + i * width, strnlen(buf.data() + i * width, width));
  return out;
}

hid_t vlenType() {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

// Rewrites every string of a saved study as variable-length with libhdf5's own writer: the
// layout TouchAffect wrote before it switched to fixed-length strings.
void rewriteStringsAsVariableLength(const std::string& file) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t vl = vlenType();
  for (const char* name : kStringAttributes) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    ASSERT_GE(a, 0) << name;
    const std::string value = readFixed(a, true, 1)[0];
    H5Aclose(a);
    H5Adelete(f, name);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t b = H5Acreate2(f, name, vl, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = value.c_str();
    ASSERT_GE(H5Awrite(b, vl, &p), 0);
    H5Aclose(b);
    H5Sclose(space);
  }
  for (const char* path : kStringDatasets) {
    if (H5Lexists(f, "/survey", H5P_DEFAULT) <= 0 && std::string(path).starts_with("/survey"))
      continue;
    if (H5Lexists(f, path, H5P_DEFAULT) <= 0) continue;
    const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    const auto n = size_t(H5Sget_simple_extent_npoints(space));
    const std::vector<std::string> values = readFixed(d, false, n);
    H5Dclose(d);
    H5Ldelete(f, path, H5P_DEFAULT);
    const hid_t e = H5Dcreate2(f, path, vl, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<const char*> ptrs;
    for (const auto& v : values)
      ptrs.push_back(v.c_str());
    if (n > 0) {
      ASSERT_GE(H5Dwrite(e, vl, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), 0);
    }
    H5Dclose(e);
    H5Sclose(space);
  }
  H5Tclose(vl);
  H5Fclose(f);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST_F(StudyH5, WritesFixedLengthStringsOnly) {
  saveStudy(randomStudy(true, true), file_);
  const hid_t f = H5Fopen(file_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* name : kStringAttributes) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    EXPECT_FALSE(isVariableLength(a, true)) << name;
    H5Aclose(a);
  }
  for (const char* path : kStringDatasets) {
    const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    ASSERT_GE(d, 0) << path;
    EXPECT_FALSE(isVariableLength(d, false)) << path;
    H5Dclose(d);
  }
  H5Fclose(f);
  // Not a byte of the file is a global heap collection.
  EXPECT_EQ(slurp(file_).find("GCOL"), std::string::npos);
}

TEST_F(StudyH5, ReadsVariableLengthStringsOfEarlierFiles) {
  for (bool survey : {true, false}) {
    const Study s = randomStudy(true, survey);
    saveStudy(s, file_);
    rewriteStringsAsVariableLength(file_);
    ASSERT_NE(slurp(file_).find("GCOL"), std::string::npos);  // really on the global heap now
    expectSameStudy(s, loadStudy(file_));
  }
}

TEST_F(StudyH5, ReadsAStudyWrittenByH5py) {
  // tests/data/h5py/write_study.py (the recipe of docs/formats.md): h5py's default strings are
  // variable-length, on the global heap.
  const std::string path = std::string(TOUCHAFFECT_SOURCE_DIR) + "/tests/data/h5py/study_h5py.h5";
  ASSERT_NE(slurp(path).find("GCOL"), std::string::npos);
  const Study s = loadStudy(path);
  EXPECT_EQ(s.name, "written by h5py");
  EXPECT_EQ(s.participants, (std::vector<std::string>{"P01", "P02"}));
  ASSERT_EQ(s.layout.channelCount(), 3);
  EXPECT_EQ(s.layout.pressure[2].name, "tail");
  EXPECT_EQ(s.layout.pressure[1].region, "back");
  EXPECT_EQ(s.emotions.size(), 9u);
  EXPECT_EQ(s.emotions[8].name, "relaxed");
  ASSERT_EQ(s.trials.size(), 4u);
  EXPECT_EQ(s.trials[3].id, "P02-02");
  EXPECT_EQ(s.trials[3].conditions.at("cover"), "fur");
  EXPECT_EQ(s.trials[1].pressure.rows(), 60);
  EXPECT_EQ(s.trials[1].pressure(2, 1), 414.0f);  // row 52: (52 * 7 + 50) % 1024
}

// A damaged global heap: every kind of damage is an InputError naming the file, the object
// whose string lives there and what was wrong, before libhdf5 reads a byte of the heap (libhdf5
// 1.10.8 itself crashes on these: docs/reliability.md, finding 3).
class StudyH5DamagedHeap : public StudyH5 {
 protected:
  // Saves a study with variable-length strings and returns the offset of its first collection.
  size_t saveWithHeap() {
    saveStudy(randomStudy(true, true), file_);
    rewriteStringsAsVariableLength(file_);
    const size_t at = slurp(file_).find("GCOL");
    EXPECT_NE(at, std::string::npos);
    return at;
  }
  void patch(size_t at, const std::string& bytes) {
    std::string data = slurp(file_);
    data.replace(at, bytes.size(), bytes);
    spit(file_, data);
  }
  static std::string le(uint64_t v, size_t n) {
    std::string s;
    for (size_t i = 0; i < n; ++i)
      s += char((v >> (8 * i)) & 0xff);
    return s;
  }
  void expectDamaged(const std::string& what) {
    const std::string m = loadError(file_);
    EXPECT_HAS(m, file_ + ":/ attribute 'format'");  // the first string read
    EXPECT_HAS(m, "global heap");
    EXPECT_HAS(m, what);
    EXPECT_HAS(m, "the file is damaged");
  }
};

TEST_F(StudyH5DamagedHeap, ObjectSizeBeyondTheCollection) {
  // The first object's size field (after index, reference count and 4 reserved bytes): the
  // 2^62-byte length of the fuzzer's reproducer.
  patch(saveWithHeap() + 16 + 8, le(uint64_t(1) << 62, 8));
  expectDamaged("does not fit in its");
}

TEST_F(StudyH5DamagedHeap, ObjectIndexNotInTheCollection) {
  patch(saveWithHeap() + 16, le(999, 2));  // object 1 (the format string) renumbered
  expectDamaged("has no such object");
}

TEST_F(StudyH5DamagedHeap, NotACollection) {
  patch(saveWithHeap(), "XCOL");
  expectDamaged("is not a heap collection");
}

TEST_F(StudyH5DamagedHeap, CollectionLargerThanTheFile) {
  patch(saveWithHeap() + 8, le(uint64_t(1) << 40, 8));
  expectDamaged("more than the file holds");
}

TEST_F(StudyH5DamagedHeap, StringLongerThanItsObject) {
  // Object 1 (the format string, 17 bytes) shrunk to 3 bytes: the reference still says 17.
  patch(saveWithHeap() + 16 + 8, le(3, 8));
  expectDamaged("string of 17 bytes, but its object 1 in the global heap at address");
  EXPECT_HAS(loadError(file_), "holds 3; the file is damaged");
}

TEST_F(StudyH5DamagedHeap, TheFuzzersReproducerIsAnInputError) {
  const std::string path = std::string(TOUCHAFFECT_SOURCE_DIR) +
                           "/tests/fuzz/regressions/study_h5/libhdf5_H5HG_read_memcpy_overlap";
  ASSERT_TRUE(fs::exists(path));
  fs::copy_file(path, file_);
  const std::string m = loadError(file_);
  EXPECT_HAS(m, file_ + ":/ attribute 'format': the global heap at address 2048");
  EXPECT_HAS(m, "does not fit in its 4096 bytes; the file is damaged");
}

TEST_F(StudyH5DamagedHeap, CompactDatasetTooSmallForItsShapeIsAnInputError) {
  // Found by fuzzing: a compact dataset of 4 strings whose object header holds none of their bytes
  // made libhdf5 1.10.8 memcpy from a null pointer in H5Dread.
  const std::string path =
      std::string(TOUCHAFFECT_SOURCE_DIR) +
      "/tests/fuzz/regressions/study_h5/libhdf5_compact_dataset_without_its_data";
  ASSERT_TRUE(fs::exists(path));
  fs::copy_file(path, file_);
  EXPECT_HAS(loadError(file_), file_ +
                                   ":/layout/channel_names: holds 0 bytes of data, too few "
                                   "for 4 elements of 16 bytes; the file is damaged");
}

}  // namespace
}  // namespace ta::io
