// Reading torch.save files: the fixture's checkpoint and the pickle-feature files in both
// formats, compared with the expected tensors; corrupt and truncated files.
#include "monolss/nn/torchio/torch_file.h"

#include <cmath>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"
#include "monolss/nn/torchio/pickle_reader.h"
#include "monolss/nn/torchio/torch_file_writer.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using torchio::pickle::Value;
using torchio::pickle::ValuePtr;

std::string FixtureDir() { return testing::SharedDir() + "/fixtures/monolss_reference/"; }

std::vector<double> Elements(const torchio::TorchFile& file, const torchio::pickle::TensorRef& t) {
  std::vector<double> out;
  for (int64_t i = 0; i < t.NumElements(); ++i) out.push_back(torchio::TensorElement(file, t, i));
  return out;
}

const torchio::pickle::TensorRef& TensorAt(const ValuePtr& dict, const std::string& key) {
  const ValuePtr v = dict ? dict->Get(key) : nullptr;
  if (!v || v->kind != Value::Kind::kTensor) throw std::runtime_error("no tensor " + key);
  return v->tensor;
}

void ExpectPickleFeatures(const std::string& name, torchio::TorchFile::Format format) {
  const torchio::TorchFile file = torchio::ReadTorchFile(FixtureDir() + name);
  const torchio::TorchFile expected = torchio::ReadTorchFile(FixtureDir() + "pickle_features_expected.pt");
  EXPECT_EQ(file.format, format);
  ASSERT_EQ(file.root->kind, Value::Kind::kDict);
  EXPECT_EQ(file.root->Get("epoch")->i, 7);
  const ValuePtr model = file.root->Get("model_state");
  ASSERT_TRUE(model);
  // OrderedDict with _metadata = {'': {'version': 1}, 'conv': {'version': 1}, 'bn': {'version': 2}}
  ASSERT_TRUE(model->attributes.count("_metadata"));
  const ValuePtr metadata = model->attributes.at("_metadata");
  ASSERT_EQ(metadata->dict.size(), 3u);
  EXPECT_EQ(metadata->Get("bn")->Get("version")->i, 2);
  EXPECT_EQ(metadata->Get("")->Get("version")->i, 1);
  std::vector<std::string> keys;
  for (const auto& [k, v] : model->dict) keys.push_back(k->s);
  EXPECT_EQ(keys, (std::vector<std::string>{"conv.weight", "bn.weight", "bn.bias", "bn.running_mean",
                                            "bn.running_var", "bn.num_batches_tracked",
                                            "proj.weight_view", "proj.weight_alias"}));
  for (const std::string& key : keys) {
    const torchio::pickle::TensorRef& got = TensorAt(model, key);
    const torchio::pickle::TensorRef& want = TensorAt(expected.root, key);
    EXPECT_EQ(got.sizes, want.sizes) << key;
    EXPECT_EQ(got.dtype, want.dtype) << key;
    EXPECT_EQ(Elements(file, got), Elements(expected, want)) << key;
  }
  // The non-contiguous view and its alias share one 48-element storage.
  const torchio::pickle::TensorRef& view = TensorAt(model, "proj.weight_view");
  const torchio::pickle::TensorRef& alias = TensorAt(model, "proj.weight_alias");
  EXPECT_EQ(view.storage_offset, 10);
  EXPECT_EQ(view.strides, (std::vector<int64_t>{8, 2}));
  EXPECT_EQ(view.storage_key, alias.storage_key);
  EXPECT_EQ(file.storages.at(view.storage_key).numel, 48);
  EXPECT_EQ(TensorAt(model, "bn.num_batches_tracked").dtype, torchio::pickle::DType::kInt64);

  // Optimizer state: Adam moments per parameter, the param group with a betas tuple and None.
  const ValuePtr optimizer = file.root->Get("optimizer_state");
  ASSERT_TRUE(optimizer);
  const ValuePtr state = optimizer->Get("state");
  ASSERT_EQ(state->dict.size(), 3u);
  for (const auto& [index, entry] : state->dict) {
    for (const char* field : {"step", "exp_avg", "exp_avg_sq"}) {
      const ValuePtr v = entry->Get(field);
      ASSERT_TRUE(v) << field;
      const std::string key = "optimizer_state.state." + std::to_string(index->i) + "." + field;
      if (v->kind == Value::Kind::kTensor) {
        EXPECT_EQ(Elements(file, v->tensor), Elements(expected, TensorAt(expected.root, key))) << key;
      }
    }
  }
  const ValuePtr group = optimizer->Get("param_groups")->items.at(0);
  EXPECT_DOUBLE_EQ(group->Get("lr")->f, 0.001);
  EXPECT_DOUBLE_EQ(group->Get("betas")->items.at(1)->f, 0.999);
  EXPECT_EQ(group->Get("amsgrad")->kind, Value::Kind::kBool);
  EXPECT_EQ(group->Get("foreach")->kind, Value::Kind::kNone);
  EXPECT_EQ(group->Get("params")->items.size(), 3u);
}

TEST(TorchFile, ReadsTheZipFormat) {
  MONOLSS_REQUIRE_SHARED();
  ExpectPickleFeatures("pickle_features_zip.pth", torchio::TorchFile::Format::kZip);
}

TEST(TorchFile, ReadsTheLegacyFormatOfTorch13) {
  MONOLSS_REQUIRE_SHARED();
  ExpectPickleFeatures("pickle_features_legacy.pth", torchio::TorchFile::Format::kLegacy);
}

TEST(TorchFile, ReadsTheOfficialCheckpoint) {
  MONOLSS_REQUIRE_SHARED();
  const torchio::TorchFile file = torchio::ReadTorchFile(FixtureDir() + "checkpoint_zip.pth");
  EXPECT_EQ(file.root->Get("epoch")->i, 2);
  const ValuePtr model = file.root->Get("model_state");
  ASSERT_TRUE(model);
  EXPECT_EQ(model->dict.size(), 374u);
  EXPECT_EQ(model->attributes.at("_metadata")->dict.size(), 252u);
  for (const auto& [key, value] : model->dict) {
    EXPECT_EQ(key->s.rfind("module.", 0), std::string::npos);
    EXPECT_EQ(value->kind, Value::Kind::kTensor) << key->s;
  }
  const torchio::pickle::TensorRef& conv = TensorAt(model, "backbone.base_layer.0.weight");
  EXPECT_EQ(conv.sizes, (std::vector<int64_t>{16, 3, 7, 7}));
  const ValuePtr groups = file.root->Get("optimizer_state")->Get("param_groups");
  ASSERT_EQ(groups->items.size(), 2u);
  EXPECT_EQ(groups->items[0]->Get("params")->items.size(), 77u);
  EXPECT_EQ(groups->items[1]->Get("params")->items.size(), 135u);
  EXPECT_DOUBLE_EQ(groups->items[1]->Get("weight_decay")->f, 1e-5);
}

// Bytes changed inside a stored tensor: the member's CRC no longer matches, and the file is
// refused naming it, from memory and from the file alike.
TEST(TorchFile, ZipMembersWithAWrongCrcAreRefused) {
  MONOLSS_REQUIRE_SHARED();
  const std::string path = FixtureDir() + "pickle_features_zip.pth";
  const torchio::TorchFile file = torchio::ReadTorchFile(path);
  std::string bytes = testing::ReadFile(path);
  const std::string& storage = file.storages.begin()->second.bytes;
  const size_t at = bytes.find(storage);
  ASSERT_NE(at, std::string::npos);
  bytes[at + storage.size() / 2] ^= 0x40;
  try {
    torchio::ParseTorchFile(bytes, "damaged.pth");
    FAIL() << "a damaged tensor loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("damaged.pth: not a readable torch.save file: zip member"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fails its CRC check"), std::string::npos) << e.what();
  }
  testing::ScratchDir dir;
  EXPECT_THROW(torchio::ReadTorchFile(dir.Write("damaged.pth", bytes)), Error);
}

TEST(TorchFile, TruncatedOrCorruptFilesAreErrorsNotCrashes) {
  MONOLSS_REQUIRE_SHARED();
  for (const char* name : {"pickle_features_legacy.pth", "pickle_features_zip.pth"}) {
    const std::string bytes = ReadTextFile(FixtureDir() + name);
    int errors = 0;
    for (size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 300) {
      try {
        torchio::ParseTorchFile(bytes.substr(0, cut), name);
      } catch (const Error& e) {
        ++errors;
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
      }
    }
    EXPECT_GT(errors, 250) << name;
    std::string flipped = bytes;  // flipped bytes: an error or a parse, never a crash
    for (size_t k = 7; k < flipped.size(); k += 97) {
      flipped[k] ^= 0x5a;
      try {
        torchio::ParseTorchFile(flipped, name);
      } catch (const Error&) {
      }
    }
  }
  EXPECT_THROW(torchio::ParseTorchFile("", "empty"), Error);
  EXPECT_THROW(torchio::ParseTorchFile("hello world", "text"), Error);
}

// Two files describe the same objects: same tree, same tensor values, same sharing.
void ExpectSameTree(const torchio::TorchFile& a, const ValuePtr& x, const torchio::TorchFile& b, const ValuePtr& y,
                    const std::string& where) {
  ASSERT_EQ(x->kind, y->kind) << where;
  switch (x->kind) {
    case Value::Kind::kTensor:
      EXPECT_EQ(x->tensor.sizes, y->tensor.sizes) << where;
      EXPECT_EQ(x->tensor.strides, y->tensor.strides) << where;
      EXPECT_EQ(x->tensor.storage_offset, y->tensor.storage_offset) << where;
      EXPECT_EQ(Elements(a, x->tensor), Elements(b, y->tensor)) << where;
      break;
    case Value::Kind::kDict:
      ASSERT_EQ(x->dict.size(), y->dict.size()) << where;
      ASSERT_EQ(x->attributes.size(), y->attributes.size()) << where;
      for (size_t i = 0; i < x->dict.size(); ++i) {
        ExpectSameTree(a, x->dict[i].first, b, y->dict[i].first, where + "/key");
        ExpectSameTree(a, x->dict[i].second, b, y->dict[i].second,
                       where + "/" + (x->dict[i].first->kind == Value::Kind::kString ? x->dict[i].first->s : "?"));
      }
      for (const auto& [name, value] : x->attributes) {
        ExpectSameTree(a, value, b, y->attributes.at(name), where + "." + name);
      }
      break;
    case Value::Kind::kTuple:
    case Value::Kind::kList:
      ASSERT_EQ(x->items.size(), y->items.size()) << where;
      for (size_t i = 0; i < x->items.size(); ++i) ExpectSameTree(a, x->items[i], b, y->items[i], where + "[]");
      break;
    default:
      EXPECT_EQ(x->i, y->i) << where;
      EXPECT_EQ(x->b, y->b) << where;
      EXPECT_EQ(x->s, y->s) << where;
      if (!(std::isnan(x->f) && std::isnan(y->f))) EXPECT_EQ(x->f, y->f) << where;
  }
}

TEST(TorchFileWriter, RoundTripsBothFormatsAndTheOfficialCheckpoint) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  for (const char* name : {"pickle_features_zip.pth", "pickle_features_legacy.pth", "checkpoint_zip.pth"}) {
    const torchio::TorchFile original = torchio::ReadTorchFile(FixtureDir() + name);
    const std::string path = dir.path() + "/" + name;
    torchio::WriteTorchFile(path, original.root, original.storages);
    const torchio::TorchFile back = torchio::ReadTorchFile(path);
    EXPECT_EQ(back.format, torchio::TorchFile::Format::kZip);
    ExpectSameTree(original, original.root, back, back.root, name);
    EXPECT_EQ(back.storages.size(), original.storages.size()) << name;
  }
  // Shared storages stay shared.
  const torchio::TorchFile back = torchio::ReadTorchFile(dir.path() + "/pickle_features_legacy.pth");
  const ValuePtr model = back.root->Get("model_state");
  EXPECT_EQ(TensorAt(model, "proj.weight_view").storage_key, TensorAt(model, "proj.weight_alias").storage_key);
}

TEST(Unpickle, HandlesTheOpcodesTorchUses) {
  // pickle.dumps({'a': 1, 'b': (2, None, True, 1.5, 2**40, -3)}, protocol=2): SETITEMS, MARK,
  // BININT1, NONE, NEWTRUE, BINFLOAT, LONG1, BININT, TUPLE, memo puts.
  const unsigned char bytes[] = {
      128, 2, 125, 113, 0, 40, 88, 1, 0, 0, 0, 97, 113, 1, 75, 1, 88, 1, 0, 0, 0, 98, 113, 2,
      40, 75, 2, 78, 136, 71, 63, 248, 0, 0, 0, 0, 0, 0, 138, 6, 0, 0, 0, 0, 0, 1, 74, 253,
      255, 255, 255, 116, 113, 3, 117, 46};
  const std::string data(reinterpret_cast<const char*>(bytes), sizeof(bytes));
  const torchio::pickle::Unpickled u = torchio::pickle::Unpickle(data, "inline");
  ASSERT_EQ(u.value->kind, Value::Kind::kDict);
  EXPECT_EQ(u.value->Get("a")->i, 1);
  const ValuePtr b = u.value->Get("b");
  ASSERT_EQ(b->items.size(), 6u);
  EXPECT_EQ(b->items[1]->kind, Value::Kind::kNone);
  EXPECT_TRUE(b->items[2]->b);
  EXPECT_DOUBLE_EQ(b->items[3]->f, 1.5);
  EXPECT_EQ(b->items[4]->i, int64_t{1} << 40);
  EXPECT_EQ(b->items[5]->i, -3);
  EXPECT_EQ(u.bytes_consumed, data.size());
  EXPECT_THROW(torchio::pickle::Unpickle(data.substr(0, 30), "inline"), Error);  // truncated
  // A list appended to itself through the memo (EMPTY_LIST BINPUT 0 BINGET 0 APPEND STOP)
  // would leak; cyclic structures are rejected.
  EXPECT_THROW(torchio::pickle::Unpickle(std::string("]q\x00h\x00a.", 7), "inline"), Error);
  EXPECT_THROW(torchio::pickle::Unpickle("\x80\x02\xff", "inline"), Error);
}

}  // namespace
}  // namespace monolss
