// Checkpoints are files from someone else: crafted ones must be refused quickly, with a clear
// error, within bounded memory, and never run or accept anything but tensors and plain values.
// Each case is built here, in the test: pickle bombs (deep nesting, opcode floods, memo floods),
// foreign globals, cycles, zip entries whose sizes lie (relabelled dtypes, deflate bombs),
// duplicate entries, a big-endian byte order, and weights that cannot be weights (finite
// weights whose activations overflow give non-finite detections, which WriteDetections refuses:
// tests/core/detection_test.cc).
#include <gtest/gtest.h>
#include <zip.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>

#include "monolss/core/error.h"
#include "monolss/nn/detect/internal/network.h"
#include "monolss/nn/torchio/pickle_reader.h"
#include "monolss/nn/torchio/state_dict.h"
#include "monolss/nn/torchio/torch_file.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

// The error a call throws ("" when it returns).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string UnpickleError(const std::string& pickle) {
  return ErrorOf([&] { torchio::pickle::Unpickle(pickle, "crafted.pkl"); });
}

std::string Repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i) out += s;
  return out;
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

TEST(HostilePickle, DeepNestingIsRefusedWithoutRecursion) {
  // 10^6 nested tuples: EMPTY_TUPLE, then TUPLE1 around it a million times (1 MB).
  EXPECT_HAS(UnpickleError(")" + Repeat("\x85", 1000000) + "."), "nested deeper than 100 levels");
  // 3 * 10^4 nested lists by marks: MARK ... LIST.
  EXPECT_HAS(UnpickleError(Repeat("(", 30000) + "]" + Repeat("l", 30000) + "."),
             "nested deeper than 100 levels");
  // 100 levels are fine.
  EXPECT_EQ(UnpickleError(")" + Repeat("\x85", 98) + "."), "");
}

TEST(HostilePickle, FloodsOfOpcodesAndMemoEntriesAreBounded) {
  // 10 MB of NONE: one shared None, and a bound on stack operations.
  EXPECT_HAS(UnpickleError(Repeat("N", 10000000) + "."), "stack operations");
  // A million distinct ints.
  EXPECT_HAS(UnpickleError(Repeat("K\x01", 1100000) + "."), "objects");
  // Memo entries at ever new indices (LONG_BINPUT).
  std::string memo = "N";
  for (uint32_t i = 0; i < 1100000; ++i) {
    memo += 'r';
    memo.append(reinterpret_cast<const char*>(&i), 4);
  }
  EXPECT_HAS(UnpickleError(memo + "."), "memo entries");
  // A huge memo index alone is fine (no table of that size is made).
  EXPECT_EQ(UnpickleError(std::string("Nr\xff\xff\xff\x7f.", 7)), "");
}

TEST(HostilePickle, ForeignGlobalsAreRefusedByNameAndPosition) {
  // pickle.dumps(posix.system('echo hi')) as protocol 0/2 would write it: GLOBAL, MARK, string,
  // TUPLE, REDUCE.
  const std::string system =
      "\x80\x02"
      "cposix\nsystem\n(X\x07\x00\x00\x00"
      "echo hitR.";
  EXPECT_HAS(UnpickleError(system), "the global 'posix.system' at byte 2 is not allowed");
  // STACK_GLOBAL builtins.eval.
  const std::string eval =
      "\x8c\x08"
      "builtins"
      "\x8c\x04"
      "eval"
      "\x93"
      "\x8c\x01"
      "1"
      "\x85R.";
  EXPECT_HAS(UnpickleError(eval), "the global 'builtins.eval' at byte 16 is not allowed");
  // A model class (a whole pickled nn.Module) is refused the same way.
  EXPECT_HAS(UnpickleError("clib.models.MonoLSS\nMonoLSS\n)\x81."), "'lib.models.MonoLSS.MonoLSS'");
  // A storage type is allowed as a name, but cannot be called.
  EXPECT_HAS(UnpickleError("ctorch\nFloatStorage\n)R."), "torch.FloatStorage cannot be called");
}

TEST(HostilePickle, ContainersCannotChangeAfterUseSoNoCycles) {
  // EMPTY_LIST BINPUT 0 EMPTY_LIST BINGET 0 APPEND APPEND: the first list goes into the second,
  // then the second into the first.
  EXPECT_HAS(UnpickleError(std::string("]q\x00]h\x00"
                                       "aa.",
                                       10)),
             "changed after it was used");
  EXPECT_HAS(UnpickleError(std::string("]q\x00h\x00"
                                       "a.",
                                       7)),
             "inside itself");
  // A dict given its own memo reference as a value.
  EXPECT_HAS(UnpickleError(std::string("}q\x00K\x01h\x00s.", 9)), "inside itself");
}

// --- zip level: a copy of a real torch.save zip, changed with libzip.

std::string FixtureDir() { return testing::SharedDir() + "/fixtures/monolss_reference/"; }

// Writes `bytes` to `path`, applies `edit` to the archive there, returns the new bytes.
template <typename Edit>
std::string EditZip(const std::string& bytes, const std::string& path, Edit edit) {
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
  int error = 0;
  zip_t* z = zip_open(path.c_str(), 0, &error);
  if (!z) throw std::runtime_error("zip_open");
  edit(z);
  if (zip_close(z) != 0) throw std::runtime_error(zip_strerror(z));
  return testing::ReadFile(path);
}

void Put(zip_t* z, const std::string& name, const std::string& data, bool deflate = false) {
  // zip_source_buffer reads at zip_close: a copy that libzip frees then (freep = 1).
  void* copy = std::malloc(data.size() + 1);
  std::memcpy(copy, data.data(), data.size());
  zip_source_t* s = zip_source_buffer(z, copy, data.size(), 1);
  const zip_int64_t index = zip_file_add(z, name.c_str(), s, ZIP_FL_OVERWRITE);
  if (index < 0) throw std::runtime_error("zip_file_add " + name);
  zip_set_file_compression(z, index, deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
}

std::string ZipEntry(const std::string& bytes, const std::string& path, const std::string& name) {
  std::string out;
  EditZip(bytes, path, [&](zip_t* z) {
    zip_stat_t st;
    zip_stat(z, name.c_str(), 0, &st);
    out.resize(st.size);
    zip_file_t* f = zip_fopen(z, name.c_str(), 0);
    zip_fread(f, out.data(), st.size);
    zip_fclose(f);
  });
  return out;
}

std::string ParseError(const std::string& bytes) {
  return ErrorOf([&] { torchio::ParseTorchFile(bytes, "crafted.pth"); });
}

class HostileZip : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::SharedDir().empty())
      GTEST_SKIP() << "SKIPPED: the shared data directory (../shared) is absent";
    original_ = testing::ReadFile(FixtureDir() + "pickle_features_zip.pth");
    pickle_ = ZipEntry(original_, dir_.path() + "/read.zip", "pickle_features_zip/data.pkl");
    ASSERT_EQ(ParseError(original_), "");
  }
  std::string Edited(const std::function<void(zip_t*)>& edit) {
    return EditZip(original_, dir_.path() + "/edit.zip", edit);
  }
  testing::ScratchDir dir_;
  std::string original_, pickle_;
};

TEST_F(HostileZip, ARelabelledDtypeNoLongerFitsItsEntry) {
  // FloatStorage -> HalfStorage in data.pkl: the storages' entries hold twice the bytes.
  std::string relabelled = pickle_;
  const size_t at = relabelled.find("FloatStorage");
  ASSERT_NE(at, std::string::npos);
  relabelled.replace(at, 12, "HalfStorage");
  const std::string bytes =
      Edited([&](zip_t* z) { Put(z, "pickle_features_zip/data.pkl", relabelled); });
  EXPECT_HAS(ParseError(bytes), "bytes where its tensors need");
}

TEST_F(HostileZip, ADeflateBombIsRefusedBeforeItIsInflated) {
  // A storage entry of 64 MB of zeros, deflated to ~64 kB: its declared size is not its tensors'.
  const std::string bytes = Edited([&](zip_t* z) {
    Put(z, "pickle_features_zip/data/0", std::string(size_t{64} << 20, '\0'), /*deflate=*/true);
  });
  ASSERT_LT(bytes.size(), size_t{1} << 20);
  EXPECT_HAS(ParseError(bytes), "holds 67108864 bytes where its tensors need");
  // The same for the pickle itself: more than the 64 MB allowed.
  const std::string big_pickle = Edited([&](zip_t* z) {
    Put(z, "pickle_features_zip/data.pkl", pickle_ + std::string((size_t{64} << 20) + 1, '\0'),
        true);
  });
  EXPECT_HAS(ParseError(big_pickle), "more than the 67108864 allowed");
}

TEST_F(HostileZip, DuplicateEntriesAndABigEndianByteOrderAreRefused) {
  // An extra entry, renamed in the archive's bytes to an existing storage's name.
  std::string bytes =
      Edited([&](zip_t* z) { Put(z, "pickle_features_zip/data/Z", std::string(4, '\0')); });
  for (size_t at; (at = bytes.find("pickle_features_zip/data/Z")) != std::string::npos;) {
    bytes[at + std::strlen("pickle_features_zip/data/")] = '0';
  }
  EXPECT_HAS(ParseError(bytes), "two entries named pickle_features_zip/data/0");
  EXPECT_HAS(ParseError(Edited([&](zip_t* z) { Put(z, "pickle_features_zip/byteorder", "big"); })),
             "in 'big' byte order");
  EXPECT_EQ(
      ParseError(Edited([&](zip_t* z) { Put(z, "pickle_features_zip/byteorder", "little"); })), "");
}

TEST(HostileCheckpointFile, SpecialFilesAreRefusedByName) {
  for (const char* path : {"/dev/zero", "/dev/null"}) {
    EXPECT_HAS(ErrorOf([&] { torchio::ReadTorchFile(path); }), "not a regular file");
  }
  testing::ScratchDir dir;
  EXPECT_HAS(ErrorOf([&] { torchio::ReadTorchFile(dir.path()); }), "a directory");
}

// --- weights: the real checkpoint with one tensor changed in memory.

class HostileWeights : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    checkpoint_ =
        new torchio::TorchFile(torchio::ReadTorchFile(FixtureDir() + "checkpoint_zip.pth"));
  }
  static void TearDownTestSuite() { delete checkpoint_; }
  // The network's error after `value` is written at element 0 of tensor `name`.
  static std::string ErrorWith(const std::string& name, float value) {
    torchio::TorchFile file = *checkpoint_;
    for (const auto& [key, ref] : torchio::StateDictTensors(file, "checkpoint_zip.pth")) {
      if (key != name) continue;
      std::memcpy(file.storages.at(ref.storage_key).bytes.data() + ref.storage_offset * 4, &value,
                  4);
    }
    return ErrorOf([&] { detect::Network(std::move(file), "checkpoint_zip.pth", 64, 64); });
  }
  static torchio::TorchFile* checkpoint_;
};
torchio::TorchFile* HostileWeights::checkpoint_ = nullptr;

TEST_F(HostileWeights, NonFiniteWeightsAndNegativeVariancesAreRefusedByName) {
  MONOLSS_REQUIRE_SHARED();
  EXPECT_HAS(ErrorWith("backbone.level2.tree1.conv1.weight", NAN),
             "backbone.level2.tree1.conv1.weight is not finite (nan at element 0)");
  EXPECT_HAS(ErrorWith("heatmap.2.bias", INFINITY), "heatmap.2.bias is not finite");
  EXPECT_HAS(ErrorWith("backbone.base_layer.1.running_var", -1.f),
             "backbone.base_layer.1.running_var has a negative variance");
  EXPECT_EQ(ErrorWith("backbone.base_layer.1.weight", 1.f),
            "");  // a plain change is a plain checkpoint
}

}  // namespace
}  // namespace monolss
